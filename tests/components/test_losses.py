"""Each loss against a value computed by hand from the paper's formulas."""

from __future__ import annotations

import pytest
import torch

from mute_slam.components import DepthLoss, FreeSpaceLoss, RGBLoss, TSDFLoss
from mute_slam.errors import DataError
from mute_slam.structures import RenderOutput

DELTA = 0.1


def _output():
    # Two rays, measured depth 1.0 and 2.0; four samples each.
    z = torch.tensor([[0.5, 0.97, 1.08, 1.5], [1.0, 1.95, 2.02, 2.3]])
    tsdf = torch.tensor([[0.8, 0.2, -0.5, -1.0], [1.0, 0.6, -0.1, 0.4]])
    return RenderOutput(
        rgb=torch.tensor([[0.5, 0.5, 0.5], [1.0, 0.0, 0.0]]),
        depth=torch.tensor([1.1, 1.9]),
        weights=torch.zeros(2, 4),
        z=z,
        tsdf=tsdf,
        truncation=DELTA,
    )


RGB = torch.tensor([[0.4, 0.5, 0.7], [1.0, 0.0, 0.3]])
DEPTH = torch.tensor([1.0, 2.0])


def test_rgb_loss():
    expected = 2.0 * (0.01 + 0 + 0.04 + 0 + 0 + 0.09) / 6
    assert float(RGBLoss(weight=2.0)(_output(), RGB, DEPTH)) == pytest.approx(expected)


def test_depth_loss():
    expected = 0.5 * (0.01 + 0.01) / 2
    assert float(DepthLoss(weight=0.5)(_output(), RGB, DEPTH)) == pytest.approx(expected)


def test_free_space_loss_both_sides_and_front_only():
    # Ray 0: z=0.5 (front, s=0.8) and z=1.5 (behind, s=-1); ray 1: z=1.0 (front, s=1) and z=2.3 (behind, s=0.4).
    both = ((0.8 - 1) ** 2 + (-1 - 1) ** 2) / 2 / 2 + ((1 - 1) ** 2 + (0.4 - 1) ** 2) / 2 / 2
    front = ((0.8 - 1) ** 2 + 0.0) / 2
    assert float(FreeSpaceLoss(weight=1.0, region="both")(_output(), RGB, DEPTH)) == pytest.approx(both)
    assert float(FreeSpaceLoss(weight=1.0, region="front")(_output(), RGB, DEPTH)) == pytest.approx(front)


def test_free_space_margin_moves_the_start_of_the_set():
    # margin 4: the set starts 0.4 from the measured depth, so ray 1's z=2.3 (0.3 behind) leaves it on the far side.
    both = ((0.8 - 1) ** 2 + (-1 - 1) ** 2) / 2 / 2 + (1 - 1) ** 2 / 2
    assert float(FreeSpaceLoss(weight=1.0, region="both", margin=4.0)(_output(), RGB, DEPTH)) == pytest.approx(both)
    # margin 6: ray 0's z=0.5 (0.5 in front) leaves too; ray 1's z=1.0 is at TSDF 1 already.
    assert float(FreeSpaceLoss(weight=1.0, margin=6.0)(_output(), RGB, DEPTH)) == 0.0
    with pytest.raises(DataError, match="margin"):
        FreeSpaceLoss(margin=0.5)


def test_tsdf_loss_mid_and_tail():
    # Residual (s * delta - (d - z))^2. Mid band |d - z| <= 0.04: ray 0 z=0.97 (s 0.2), ray 1 z=2.02 (s -0.1).
    mid = ((0.02 - 0.03) ** 2 + (-0.01 - (-0.02)) ** 2) / 2
    # Tail 0.04 < |d - z| <= 0.1: ray 0 z=1.08 (s -0.5), ray 1 z=1.95 (s 0.6).
    tail = ((-0.05 - (-0.08)) ** 2 + (0.06 - 0.05) ** 2) / 2
    value = TSDFLoss(mid_weight=200.0, tail_weight=10.0)(_output(), RGB, DEPTH)
    assert float(value) == pytest.approx(200 * mid + 10 * tail, rel=1e-5)


def test_empty_sets_give_zero_not_nan():
    out = _output()
    out.z = torch.full_like(out.z, 5.0)  # every sample far behind the surface
    assert float(TSDFLoss()(out, RGB, DEPTH)) == 0.0
    assert float(FreeSpaceLoss(region="front")(out, RGB, DEPTH)) == 0.0
