"""The trajectory part of a run's evaluation: ATE with its protocol and the top-view plot, computed once per
run for ``eval.json`` and ``metrics.json`` alike."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.errors import DataError
from mute_slam.metrics.ate import AlignedError, TooFewPairs, paired_ate
from mute_slam.metrics.plotting import plot_trajectory
from mute_slam.trajectory import Trajectory


def ate_protocol(max_difference: float) -> dict:
    return {"alignment": "rigid (Horn/Umeyama, no scale)", "pairing": "time stamp",
            "max_difference_s": max_difference, "non_finite_ground_truth": "dropped"}


def trajectory_report(est_stamps, estimated: np.ndarray, gt_stamps, ground_truth: np.ndarray,
                      plot: Path | None = None, max_difference: float = 0.02) -> dict:
    """ATE of camera-to-world poses (N, 4, 4) against the ground truth (M, 4, 4), with its protocol, as
    ``eval.json`` and ``metrics.json`` record it; with ``plot``, the top view of both (PNG)."""
    try:
        ate = paired_ate(est_stamps, estimated[:, :3, 3], gt_stamps, ground_truth[:, :3, 3], max_difference)
    except TooFewPairs as error:
        raise DataError(f"{error} of the ground truth: no ATE") from None
    if plot is not None:
        plot_trajectory(plot, ate.aligned, ate.ground_truth, ate.errors,
                        f"ATE RMSE {ate.rmse * 100:.2f} cm over {ate.pairs} poses")
    return {"ate_rmse_m": ate.rmse, "ate_mean_m": ate.mean, "ate_median_m": ate.median, "ate_max_m": ate.max,
            "ate_pairs": ate.pairs, "ate_protocol": ate_protocol(max_difference)}


def trajectory_ate(trajectory: Trajectory, max_difference: float = 0.02) -> AlignedError:
    """ATE of a trajectory in memory, its frames with a finite ground-truth pose, the same pairing and alignment
    as :func:`trajectory_report` (raises :class:`TooFewPairs` below 3 such frames)."""
    _, stamps, estimated, ground_truth = trajectory.arrays()
    known = trajectory.known().numpy()
    stamps = np.asarray(stamps)
    return paired_ate(stamps, estimated[:, :3, 3].numpy(), stamps[known], ground_truth[known, :3, 3].numpy(),
                      max_difference)
