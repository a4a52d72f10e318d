"""A sub-map: a box with its own TSDF and colour encoders (paper, Multi-map Representation), axis-aligned in a
local frame of its own; loop closure moves that frame rigidly (its pose), the tri-planes move with it."""

from __future__ import annotations

from typing import Callable

import torch
from torch import nn

from mute_slam.components.base import Encoder
from mute_slam.components.hash_encoder import HashGridEncoder

EncoderFactory = Callable[[torch.Tensor], Encoder]


class SubMap(nn.Module):
    """One local map E_k: the box it covers and the encoders of its TSDF and colour features.

    Points are encoded in the sub-map's local frame, ``pose^-1 x``; ``pose`` (local-to-world) is the identity
    until a loop closure moves the sub-map with its anchor keyframe, the frame that created it.

    Args:
        bound: (2, 3) box ``[min; max]`` in metres, in the local frame (the world's at creation).
        encoder_factory: builds one encoder for a box (called twice: TSDF, then colour).
        anchor: index of the frame that created the sub-map (-1: none known).
    """

    # One lookup pass for both tables where the encoders allow it; False encodes them one after the other
    # (the same values; ``benchmarks/frame_time.py`` times both).
    shared_lookup = True

    def __init__(self, bound: torch.Tensor, encoder_factory: EncoderFactory, anchor: int = -1) -> None:
        super().__init__()
        bound = torch.as_tensor(bound, dtype=torch.float32).detach().cpu()
        self.tsdf_encoder = encoder_factory(bound)
        self.color_encoder = encoder_factory(bound)
        for name, encoder in (("tsdf", self.tsdf_encoder), ("colour", self.color_encoder)):
            if not isinstance(encoder, Encoder):
                raise TypeError(f"encoder factory returned {type(encoder).__name__} for the {name} encoder, not an Encoder")
        self.register_buffer("bound", bound.clone())
        self.register_buffer("pose", torch.eye(4))
        self.register_buffer("anchor", torch.tensor(anchor))
        self.moved = False  # pose is not the identity: encode and contains transform their points

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        # Checkpoints from before sub-map poses have neither entry: such sub-maps never moved.
        state_dict.setdefault(prefix + "pose", torch.eye(4))
        state_dict.setdefault(prefix + "anchor", torch.tensor(-1))
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)
        self.moved = not bool(torch.equal(self.pose, torch.eye(4, device=self.pose.device)))

    def move(self, correction: torch.Tensor) -> None:
        """Left-multiply the pose by the world-frame rigid ``correction`` (4, 4): the sub-map's surfaces move
        with it, its tables are untouched."""
        self.pose.copy_(correction.to(self.pose) @ self.pose)
        self.moved = True

    def to_local(self, x: torch.Tensor) -> torch.Tensor:
        """World points (N, 3) in the sub-map's frame (differentiable in ``x``)."""
        if not self.moved:
            return x
        return (x - self.pose[:3, 3]) @ self.pose[:3, :3]

    def corners(self) -> torch.Tensor:
        """(8, 3) world corners of the box."""
        lo, hi = self.bound
        grid = torch.stack(torch.meshgrid(*[torch.stack([lo[i], hi[i]]) for i in range(3)], indexing="ij"), -1)
        local = grid.reshape(8, 3)
        return local @ self.pose[:3, :3].T + self.pose[:3, 3]

    @property
    def volume(self) -> float:
        """Box volume in m^3."""
        return float((self.bound[1] - self.bound[0]).prod())

    def encode(self, x: torch.Tensor, parts: tuple[str, ...] = ("tsdf", "color")) -> list[torch.Tensor]:
        """Features of world points ``x`` (N, 3) in this box, one tensor per entry of ``parts`` (``"tsdf"``,
        ``"color"``); hash-grid encoders that read the same corners (the default: one factory, one box) share
        one lookup pass when both are asked for."""
        x = self.to_local(x)
        shared = self.shared_encoders(parts)
        if shared is not None and len(shared) > 1:
            return shared[0].encode_with(shared[1:], x)
        return [(self.tsdf_encoder if part == "tsdf" else self.color_encoder)(x) for part in parts]

    def shared_encoders(self, parts: tuple[str, ...]) -> list[HashGridEncoder] | None:
        """The encoders of ``parts`` when they are hash grids that can share one lookup pass (see
        :meth:`HashGridEncoder.shares_lookup_with`; always for one part), else None."""
        encoders = [self.tsdf_encoder if part == "tsdf" else self.color_encoder for part in parts]
        first, *others = encoders
        if not isinstance(first, HashGridEncoder) or (others and not self.shared_lookup):
            return None
        return encoders if all(first.shares_lookup_with(other) for other in others) else None

    def contains(self, x: torch.Tensor) -> torch.Tensor:
        """(N,) mask of world points ``x`` (N, 3) inside the closed box."""
        x = self.to_local(x)
        return ((x >= self.bound[0]) & (x <= self.bound[1])).all(dim=-1)

    def extra_repr(self) -> str:
        lo, hi = self.bound.tolist()
        moved = ", moved" if self.moved else ""
        return f"bound=[{', '.join(f'{v:.2f}' for v in lo)}] .. [{', '.join(f'{v:.2f}' for v in hi)}]{moved}"
