"""Absolute trajectory error (Sturm et al. 2012): RMSE of positions after rigid (or Sim(3)) alignment."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np


def align_trajectories(
    estimated: np.ndarray, ground_truth: np.ndarray, with_scale: bool = False
) -> tuple[np.ndarray, np.ndarray, float]:
    """Rotation R (3, 3), translation t (3,) and scale s minimising |s R est + t - gt| (Umeyama 1991).

    Args:
        estimated, ground_truth: (N, 3) paired positions.
        with_scale: also estimate the scale (Sim(3)); otherwise s = 1 (rigid, as the SLAM papers report).
    """
    est, gt = np.asarray(estimated, dtype=np.float64), np.asarray(ground_truth, dtype=np.float64)
    if est.shape != gt.shape or est.ndim != 2 or est.shape[1] != 3:
        raise ValueError(f"trajectories must both be (N, 3), got {est.shape} and {gt.shape}")
    if len(est) < 3:
        raise ValueError(f"need at least 3 paired poses to align, got {len(est)}")
    mu_e, mu_g = est.mean(0), gt.mean(0)
    e, g = est - mu_e, gt - mu_g
    u, d, vt = np.linalg.svd(g.T @ e / len(est))
    sign = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[2, 2] = -1
    rotation = u @ sign @ vt
    scale = float(np.trace(np.diag(d) @ sign) / e.var(0).sum()) if with_scale else 1.0
    return rotation, mu_g - scale * rotation @ mu_e, scale


@dataclass
class AlignedError:
    """ATE statistics in metres over the paired, finite poses."""

    rmse: float
    mean: float
    median: float
    max: float
    pairs: int
    errors: np.ndarray


def absolute_trajectory_error(
    estimated: np.ndarray, ground_truth: np.ndarray, alignment: Literal["rigid", "sim3", "none"] = "rigid"
) -> AlignedError:
    """ATE of paired positions (N, 3); pairs whose ground truth is not finite are dropped."""
    est, gt = np.asarray(estimated, dtype=np.float64), np.asarray(ground_truth, dtype=np.float64)
    keep = np.isfinite(gt).all(1) & np.isfinite(est).all(1)
    est, gt = est[keep], gt[keep]
    if alignment == "none":
        aligned = est
    else:
        rotation, translation, scale = align_trajectories(est, gt, with_scale=alignment == "sim3")
        aligned = scale * est @ rotation.T + translation
    errors = np.linalg.norm(aligned - gt, axis=1)
    return AlignedError(float(np.sqrt((errors**2).mean())), float(errors.mean()), float(np.median(errors)),
                        float(errors.max()), int(len(errors)), errors)
