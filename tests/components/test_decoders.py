"""The two decoders: shapes, output ranges and the paper's 2 x 32 hidden layers."""

from __future__ import annotations

import pytest
import torch

from mute_slam.components import ColorDecoder, MLPDecoder, TSDFDecoder


def test_paper_shapes_and_ranges():
    tsdf, color = TSDFDecoder(32), ColorDecoder(32)
    linears = [m for m in tsdf.net if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(32, 32), (32, 32), (32, 1)]
    x = torch.randn(100, 32) * 100
    assert tsdf(x).shape == (100, 1) and bool((tsdf(x).abs() <= 1).all())
    rgb = color(x)
    assert rgb.shape == (100, 3) and bool(((rgb >= 0) & (rgb <= 1)).all())


def test_invalid_options_are_rejected():
    with pytest.raises(ValueError, match="activation"):
        MLPDecoder(32, activation="softplus")
    with pytest.raises(ValueError, match="in_dim"):
        TSDFDecoder(0)
