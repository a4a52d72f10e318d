"""Typed containers passed between components.

Conventions, everywhere in mute-slam: poses are camera-to-world 4x4 float tensors in metres with OpenCV
camera axes (x right, y down, z forward); depth is metres along the optical axis, 0 = invalid; colour is
float in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch


@dataclass
class RenderOutput:
    """What a renderer returns for R rays with N samples each.

    Args:
        rgb: (R, 3) rendered colour in [0, 1].
        depth: (R,) rendered depth in metres.
        weights: (R, N) compositing weights; each row sums to at most 1.
        z: (R, N) sample depths in metres, sorted along each ray.
        tsdf: (R, N) truncated SDF at the samples, in units of ``truncation`` (in [-1, 1]).
        truncation: the TSDF truncation distance delta in metres.
    """

    rgb: torch.Tensor
    depth: torch.Tensor
    weights: torch.Tensor
    z: torch.Tensor
    tsdf: torch.Tensor
    truncation: float

    def __post_init__(self) -> None:
        rays, samples = self.z.shape
        for name, shape in (
            ("rgb", (rays, 3)),
            ("depth", (rays,)),
            ("weights", (rays, samples)),
            ("tsdf", (rays, samples)),
        ):
            if tuple(getattr(self, name).shape) != shape:
                raise ValueError(f"RenderOutput.{name} has shape {tuple(getattr(self, name).shape)}, expected {shape}")

    def select(self, keep: torch.Tensor) -> RenderOutput:
        """The rays where ``keep`` (R,) is True."""
        return RenderOutput(self.rgb[keep], self.depth[keep], self.weights[keep], self.z[keep], self.tsdf[keep],
                            self.truncation)


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics of a ``width`` x ``height`` image; pixel (u, v) integer coordinates are centres.

    A pixel's ray in camera coordinates is ((u - cx) / fx, (v - cy) / fy, 1) (OpenCV axes).
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1 or not (self.fx > 0 and self.fy > 0):
            raise ValueError(f"invalid camera: {self}")

    def scaled(self, width: int, height: int) -> Camera:
        """The same camera at another resolution (pixel-centre convention preserved)."""
        sx, sy = width / self.width, height / self.height
        return Camera(width, height, self.fx * sx, self.fy * sy, (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5)

    def cropped(self, edge: int) -> Camera:
        """The camera of the image with ``edge`` pixels cut from every border."""
        if 2 * edge >= min(self.width, self.height):
            raise ValueError(f"crop edge {edge} leaves nothing of a {self.width}x{self.height} image")
        return Camera(self.width - 2 * edge, self.height - 2 * edge, self.fx, self.fy, self.cx - edge, self.cy - edge)

    def matrix(self) -> np.ndarray:
        """(3, 3) float64 intrinsic matrix K (for OpenCV)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def as_tensor(self) -> torch.Tensor:
        """(4,) float32 ``[fx, fy, cx, cy]``."""
        return torch.tensor([self.fx, self.fy, self.cx, self.cy], dtype=torch.float32)

    def project(self, local: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Pixel coordinates u, v (...) of camera-frame points (..., 3) and their depth z; u and v of
        points with z <= 0 (behind the camera) are finite but meaningless, so test z first."""
        z = local[..., 2]
        safe = z.clamp_min(1e-6)
        return self.fx * local[..., 0] / safe + self.cx, self.fy * local[..., 1] / safe + self.cy, z

    def pixel_directions(self) -> torch.Tensor:
        """(H, W, 3) camera-frame ray directions with unit z of every pixel."""
        v, u = torch.meshgrid(torch.arange(self.height), torch.arange(self.width), indexing="ij")
        return torch.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, torch.ones(v.shape)], dim=-1).float()


@dataclass
class Frame:
    """One RGB-D frame, as every data set yields it.

    Args:
        index: position in the sequence (0-based, after stride).
        rgb: (H, W, 3) float32 colour in [0, 1].
        depth: (H, W) float32 depth in metres along the optical axis, 0 = invalid.
        camera: intrinsics of this frame.
        pose: (4, 4) float32 ground-truth camera-to-world (OpenCV axes), or None where unknown.
        timestamp: the data set's own time stamp in seconds, else the frame index.
        source: where the frame was read from (its depth image), so a message about the frame names the file.
    """

    index: int
    rgb: torch.Tensor
    depth: torch.Tensor
    camera: Camera
    pose: torch.Tensor | None = None
    timestamp: float | None = None
    source: str = ""

    def __post_init__(self) -> None:
        h, w = self.camera.height, self.camera.width
        if tuple(self.rgb.shape) != (h, w, 3) or tuple(self.depth.shape) != (h, w):
            raise ValueError(
                f"frame {self.index}: rgb {tuple(self.rgb.shape)} / depth {tuple(self.depth.shape)} do not match "
                f"the {w}x{h} camera"
            )
        if self.pose is not None and tuple(self.pose.shape) != (4, 4):
            raise ValueError(f"frame {self.index}: pose must be 4x4, got {tuple(self.pose.shape)}")
        if self.timestamp is None:
            self.timestamp = float(self.index)

    def to(self, device) -> Frame:
        """The same frame with its tensors on ``device``."""
        pose = None if self.pose is None else self.pose.to(device)
        return Frame(self.index, self.rgb.to(device), self.depth.to(device), self.camera, pose, self.timestamp,
                     self.source)

    def describe(self) -> str:
        """``frame 12 (path/to/depth.png)``, for messages."""
        return f"frame {self.index} ({self.source})" if self.source else f"frame {self.index}"


@dataclass
class LoopEdge:
    """A verified loop: keyframe ``keyframe`` registered against the older keyframe ``match``.

    Args:
        keyframe, match: frame indices of the two keyframes.
        measured: (4, 4) ``keyframe``'s camera in ``match``'s camera frame, from RGB-D registration.
        inliers: PnP inliers of the registration.
        icp_rmse: its point-to-plane residual in metres.
        translation_gap, rotation_gap: how far (m, degrees) the estimated relative pose was from ``measured``
            when the loop was found: the drift the loop reveals.
    """

    keyframe: int
    match: int
    measured: torch.Tensor
    inliers: int
    icp_rmse: float
    translation_gap: float
    rotation_gap: float

    def state(self) -> dict:
        return dict(vars(self))

    @classmethod
    def from_state(cls, state: dict) -> LoopEdge:
        return cls(**state)
