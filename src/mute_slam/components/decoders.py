"""The two small MLPs that decode sub-map features into TSDF and colour (paper: f_s and f_c)."""

from __future__ import annotations

from typing import Literal

import torch
from torch import nn

from mute_slam.components import onednn_mlp
from mute_slam.components.base import Decoder
from mute_slam.errors import DataError

_ACTIVATIONS = {"none": nn.Identity, "tanh": nn.Tanh, "sigmoid": nn.Sigmoid}


class MLPDecoder(Decoder):
    """ReLU MLP with ``n_hidden_layers`` hidden layers of ``hidden_dim`` and an output activation.

    Args:
        in_dim: input feature length.
        out_dim: output length.
        hidden_dim: width of the hidden layers (paper: 32).
        n_hidden_layers: number of hidden layers (paper: 2).
        activation: output activation.
    """

    # True runs the layers through oneDNN on CPU float32 (:mod:`~mute_slam.components.onednn_mlp`: the same
    # values to rounding, 1.1-1.2x faster than the modules' MKL products at one batch size). Off by default:
    # oneDNN builds and caches a primitive per row count, and a run's batches vary in size, so a whole demo run
    # took 2.9 against 1.7 GB peak and 0.81 against 0.66 s/frame (docs/measurements.md, "The decoders through
    # oneDNN"); False, or any other device or dtype, runs the modules as they are.
    onednn = False

    def __init__(
        self,
        in_dim: int,
        out_dim: int = 1,
        hidden_dim: int = 32,
        n_hidden_layers: int = 2,
        activation: Literal["none", "tanh", "sigmoid"] = "none",
    ) -> None:
        super().__init__(in_dim)
        if out_dim < 1 or hidden_dim < 1 or n_hidden_layers < 0:
            raise DataError(
                f"invalid MLP: out_dim={out_dim}, hidden_dim={hidden_dim}, n_hidden_layers={n_hidden_layers}"
            )
        if activation not in _ACTIVATIONS:
            raise DataError(f"unknown decoder activation {activation!r}; choose one of {', '.join(_ACTIVATIONS)}")
        layers, width = [], in_dim
        for _ in range(n_hidden_layers):
            layers += [nn.Linear(width, hidden_dim), nn.ReLU(inplace=True)]
            width = hidden_dim
        layers += [nn.Linear(width, out_dim), _ACTIVATIONS[activation]()]
        self.net = nn.Sequential(*layers)
        self._out_dim = out_dim

    @property
    def out_dim(self) -> int:
        return self._out_dim

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        if not (self.onednn and onednn_mlp.usable(features)):
            return self.net(features)
        linears = [layer for layer in self.net if isinstance(layer, nn.Linear)]
        out = onednn_mlp.mlp(features, [layer.weight for layer in linears], [layer.bias for layer in linears])
        return self.net[-1](out)


class TSDFDecoder(MLPDecoder):
    """f_s: features to a TSDF value in [-1, 1] (tanh), in units of the truncation distance."""

    def __init__(self, in_dim: int, hidden_dim: int = 32, n_hidden_layers: int = 2) -> None:
        super().__init__(in_dim, 1, hidden_dim, n_hidden_layers, "tanh")


class ColorDecoder(MLPDecoder):
    """f_c: features to RGB in [0, 1] (sigmoid)."""

    def __init__(self, in_dim: int, hidden_dim: int = 32, n_hidden_layers: int = 2) -> None:
        super().__init__(in_dim, 3, hidden_dim, n_hidden_layers, "sigmoid")
