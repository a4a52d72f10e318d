"""The keyframe database: a compact random subset of each keyframe's valid pixels, plus its frame index.

Storing every keyframe image would not fit thousands of frames in memory (640x480 RGB-D is ~2 MB a frame);
mapping and bundle adjustment only ever sample a few hundred rays per keyframe and iteration, so a fixed
random subset of valid pixels per keyframe is kept (about 90 kB at 8192 pixels).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from mute_slam.geometry import backproject
from mute_slam.structures import Camera, Frame


@dataclass
class Keyframe:
    """Stored pixels of one keyframe.

    Args:
        index: frame index in the sequence.
        uv: (P, 2) int16 pixel coordinates (column, row).
        rgb: (P, 3) uint8 colour.
        depth: (P,) float32 depth in metres (all > 0).
        camera: the frame's intrinsics.
    """

    index: int
    uv: torch.Tensor
    rgb: torch.Tensor
    depth: torch.Tensor
    camera: Camera

    def sample(self, count: int, generator: torch.Generator | None = None):
        """(uv (n, 2) long, rgb (n, 3) float, depth (n,)) of ``count`` stored pixels drawn with replacement."""
        pick = torch.randint(0, self.uv.shape[0], (count,), generator=generator)
        return self.uv[pick].long(), self.rgb[pick].float() / 255.0, self.depth[pick]

    def points(self) -> torch.Tensor:
        """(P, 3) the stored pixels' points in the keyframe's camera frame (metres)."""
        return backproject(self.uv, self.depth, self.camera, torch.eye(4))

    def state(self) -> dict:
        c = self.camera
        return {"index": self.index, "uv": self.uv, "rgb": self.rgb, "depth": self.depth,
                "camera": [c.width, c.height, c.fx, c.fy, c.cx, c.cy]}

    @classmethod
    def from_state(cls, state: dict) -> Keyframe:
        w, h, fx, fy, cx, cy = state["camera"]
        return cls(state["index"], state["uv"], state["rgb"], state["depth"], Camera(int(w), int(h), fx, fy, cx, cy))


def valid_pixels(frame: Frame, border: int = 0) -> torch.Tensor:
    """(N, 2) long (column, row) of pixels with valid depth at least ``border`` pixels from the edge."""
    depth = frame.depth
    mask = depth > 0
    if border:
        inner = torch.zeros_like(mask)
        inner[border:-border or None, border:-border or None] = True
        mask &= inner
    rows, cols = mask.nonzero(as_tuple=True)
    return torch.stack([cols, rows], dim=-1)


class KeyframeStore:
    """Keyframes in insertion order, each a random subset of its valid pixels."""

    def __init__(self) -> None:
        self.keyframes: list[Keyframe] = []

    def __len__(self) -> int:
        return len(self.keyframes)

    def __iter__(self):
        return iter(self.keyframes)

    @property
    def indices(self) -> list[int]:
        return [k.index for k in self.keyframes]

    def __contains__(self, frame_index: int) -> bool:
        return frame_index in self.indices

    def add(self, frame: Frame, pixels: int = 8192, generator: torch.Generator | None = None) -> Keyframe:
        """Keep ``pixels`` random valid pixels of ``frame`` (all of them if it has fewer)."""
        uv = valid_pixels(frame)
        if uv.shape[0] == 0:
            raise ValueError(f"frame {frame.index} has no valid depth; it cannot become a keyframe")
        keep = torch.randperm(uv.shape[0], generator=generator)[:pixels]
        uv = uv[keep]
        rgb = (frame.rgb[uv[:, 1], uv[:, 0]] * 255 + 0.5).clamp(0, 255).to(torch.uint8)
        keyframe = Keyframe(frame.index, uv.to(torch.int16), rgb, frame.depth[uv[:, 1], uv[:, 0]].clone(), frame.camera)
        self.keyframes.append(keyframe)
        return keyframe

    def state_dict(self) -> dict:
        return {"keyframes": [k.state() for k in self.keyframes]}

    def load_state_dict(self, state: dict) -> None:
        self.keyframes = [Keyframe.from_state(s) for s in state["keyframes"]]
