"""ATE against analytic answers."""

from __future__ import annotations

import numpy as np
import pytest

from mute_slam.metrics import absolute_trajectory_error, align_trajectories


def _trajectory(n=50, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)


def _rotation(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)], [0, np.sin(0.3), np.cos(0.3)]])


def test_rotated_and_shifted_copy_has_zero_ate():
    gt = _trajectory()
    est = gt @ _rotation(0.7).T + np.array([3.0, -2.0, 1.0])
    assert absolute_trajectory_error(est, gt).rmse < 1e-9
    assert absolute_trajectory_error(est, gt, alignment="none").rmse > 1.0


def test_known_offsets_give_their_rmse():
    gt = _trajectory()
    offsets = np.zeros_like(gt)
    offsets[::2, 0], offsets[1::2, 0] = 0.01, -0.01  # zero-mean, so alignment cannot remove it
    result = absolute_trajectory_error(gt + offsets, gt)
    assert result.rmse == pytest.approx(0.01, rel=0.05)


def test_sim3_recovers_scale_and_nan_ground_truth_is_dropped():
    gt = _trajectory()
    est = 0.5 * gt @ _rotation(-0.2).T + 1.0
    rotation, translation, scale = align_trajectories(est, gt, with_scale=True)
    assert scale == pytest.approx(2.0, rel=1e-9)
    gt_nan = gt.copy()
    gt_nan[5] = np.nan
    result = absolute_trajectory_error(est, gt_nan, alignment="sim3")
    assert result.pairs == len(gt) - 1 and result.rmse < 1e-9
