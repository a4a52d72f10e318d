"""Fourier features of box coordinates followed by a learnable linear map (NeRF-style positional encoding)."""

from __future__ import annotations

import torch
from torch import nn

from mute_slam.components import Encoder


class FourierEncoder(Encoder):
    """sin/cos of the normalised coordinates at ``n_frequencies`` octaves, then a linear layer.

    Args:
        bound: (2, 3) sub-map box (given by mute-slam for each sub-map).
        n_frequencies: octaves of the encoding.
        features: output feature length.
    """

    def __init__(self, bound: torch.Tensor, n_frequencies: int = 6, features: int = 32) -> None:
        super().__init__(bound)
        if n_frequencies < 1 or features < 1:
            raise ValueError(f"n_frequencies and features must be >= 1, got {n_frequencies}, {features}")
        self.register_buffer("frequencies", 2.0 ** torch.arange(n_frequencies) * torch.pi)
        self.linear = nn.Linear(6 * n_frequencies, features)

    @property
    def out_dim(self) -> int:
        return self.linear.out_features

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        u = self.normalise(x)
        angles = (u[:, :, None] * self.frequencies).reshape(len(u), -1)
        inside = ((u >= 0) & (u <= 1)).all(dim=-1, keepdim=True)
        return self.linear(torch.cat([angles.sin(), angles.cos()], dim=-1)) * inside
