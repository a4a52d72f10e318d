"""A sub-map: an axis-aligned box with its own TSDF and colour encoders (paper, Multi-map Representation)."""

from __future__ import annotations

from typing import Callable

import torch
from torch import nn

from mute_slam.components.base import Encoder
from mute_slam.components.hash_encoder import HashGridEncoder

EncoderFactory = Callable[[torch.Tensor], Encoder]


class SubMap(nn.Module):
    """One local map E_k: the box it covers and the encoders of its TSDF and colour features.

    Args:
        bound: (2, 3) world box ``[min; max]`` in metres.
        encoder_factory: builds one encoder for a box (called twice: TSDF, then colour).
    """

    # One lookup pass for both tables where the encoders allow it; False encodes them one after the other
    # (the same values; ``benchmarks/frame_time.py`` times both).
    shared_lookup = True

    def __init__(self, bound: torch.Tensor, encoder_factory: EncoderFactory) -> None:
        super().__init__()
        bound = torch.as_tensor(bound, dtype=torch.float32).detach().cpu()
        self.tsdf_encoder = encoder_factory(bound)
        self.color_encoder = encoder_factory(bound)
        for name, encoder in (("tsdf", self.tsdf_encoder), ("colour", self.color_encoder)):
            if not isinstance(encoder, Encoder):
                raise TypeError(f"encoder factory returned {type(encoder).__name__} for the {name} encoder, not an Encoder")
        self.register_buffer("bound", bound.clone())

    @property
    def volume(self) -> float:
        """Box volume in m^3."""
        return float((self.bound[1] - self.bound[0]).prod())

    def encode(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """TSDF and colour features of world points ``x`` (N, 3) in this box; hash-grid encoders that read the
        same corners (the default: one factory, one box) share one lookup pass."""
        tsdf, color = self.tsdf_encoder, self.color_encoder
        if self.shared_lookup and isinstance(tsdf, HashGridEncoder) and tsdf.shares_lookup_with(color):
            tsdf_features, color_features = tsdf.encode_with([color], x)
            return tsdf_features, color_features
        return tsdf(x), color(x)

    def contains(self, x: torch.Tensor) -> torch.Tensor:
        """(N,) mask of world points ``x`` (N, 3) inside the closed box."""
        return ((x >= self.bound[0]) & (x <= self.bound[1])).all(dim=-1)

    def extra_repr(self) -> str:
        lo, hi = self.bound.tolist()
        return f"bound=[{', '.join(f'{v:.2f}' for v in lo)}] .. [{', '.join(f'{v:.2f}' for v in hi)}]"
