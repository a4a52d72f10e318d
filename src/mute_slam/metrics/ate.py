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
    aligned: np.ndarray  # (pairs, 3) estimated positions after the alignment
    ground_truth: np.ndarray  # (pairs, 3) the ground truth they were paired with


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
                        float(errors.max()), int(len(errors)), errors, aligned, gt)


def associate(first: np.ndarray, second: np.ndarray, max_difference: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """Indices (i, j) pairing time stamps ``first[i]`` with ``second[j]`` one to one, as TUM's ``associate.py``:
    candidate pairs within ``max_difference`` seconds, taken greedily from the closest; sorted by ``first``.

    Frame-index stamps (0, 1, 2, ...) pair equal indices.
    """
    first, second = np.asarray(first, dtype=np.float64), np.asarray(second, dtype=np.float64)
    order = np.argsort(second)
    sorted_second = second[order]
    candidates = []
    for i, stamp in enumerate(first):
        lo = np.searchsorted(sorted_second, stamp - max_difference, "left")
        hi = np.searchsorted(sorted_second, stamp + max_difference, "right")
        for k in range(lo, hi):
            gap = abs(sorted_second[k] - stamp)
            if gap < max_difference:
                candidates.append((gap, i, int(order[k])))
    candidates.sort()
    used_i, used_j, pairs = set(), set(), []
    for _, i, j in candidates:
        if i not in used_i and j not in used_j:
            used_i.add(i)
            used_j.add(j)
            pairs.append((i, j))
    pairs.sort()
    if not pairs:
        return np.zeros(0, int), np.zeros(0, int)
    i, j = np.asarray(pairs).T
    return i, j


class TooFewPairs(ValueError):
    """Fewer than 3 estimated poses pair with a ground-truth pose: no alignment is defined."""

    def __init__(self, pairs: int, max_difference: float) -> None:
        super().__init__(f"only {pairs} poses match within {max_difference} s")
        self.pairs, self.max_difference = pairs, max_difference


def paired_ate(est_stamps, est_positions, gt_stamps, gt_positions, max_difference: float = 0.02,
               alignment: Literal["rigid", "sim3", "none"] = "rigid") -> AlignedError:
    """ATE of estimated against ground-truth positions (N, 3), paired by time stamp (:func:`associate`, the
    one pairing rule of mute-slam: a run's estimate and ground truth share each frame's stamp). Raises
    :class:`TooFewPairs` below 3 pairs."""
    i, j = associate(est_stamps, gt_stamps, max_difference)
    if len(i) < 3:
        raise TooFewPairs(len(i), max_difference)
    return absolute_trajectory_error(np.asarray(est_positions)[i], np.asarray(gt_positions)[j], alignment)


def trajectory_files_error(estimated_path, groundtruth_path, alignment: Literal["rigid", "sim3", "none"] = "rigid",
                           max_difference: float = 0.02) -> AlignedError:
    """ATE between two TUM-format files, paired by time stamp (:func:`associate`)."""
    from mute_slam.trajectory_io import read_tum

    est_t, est = read_tum(estimated_path)
    gt_t, gt = read_tum(groundtruth_path)
    try:
        return paired_ate(est_t, est[:, :3, 3], gt_t, gt[:, :3, 3], max_difference, alignment)
    except TooFewPairs as error:
        raise ValueError(f"only {error.pairs} poses of {estimated_path} match {groundtruth_path} "
                         f"within {max_difference} s") from None
