"""What a finished run writes into its run folder: trajectories (TUM format) and metrics.json."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.atomic import atomic_write_json
from mute_slam.evaluation import evaluate_trajectory
from mute_slam.metrics import absolute_trajectory_error
from mute_slam.trajectory_io import write_tum


def run_folder(trainer) -> Path | None:
    """The run folder is the logger's; a Trainer without a logger (library use, tests) has none, and
    only the global-zero process writes."""
    if trainer is None or not (trainer.loggers and trainer.log_dir and trainer.is_global_zero):
        return None
    return Path(trainer.log_dir)


def write_run_outputs(run_dir: str | Path, system, gt_mesh: Path | None = None) -> dict:
    """Write ``trajectory/estimated.tum``, ``trajectory/groundtruth.tum`` (with ground truth) and
    ``metrics.json`` for ``system`` (a :class:`mute_slam.system.MuteSLAM`), and with ground truth the
    trajectory part of ``eval.json`` and its plot; returns the metrics."""
    run_dir = Path(run_dir)
    indices, stamps, estimated, ground_truth = system.trajectory.arrays()
    write_tum(run_dir / "trajectory" / "estimated.tum", stamps, estimated.numpy())
    seconds = system.frame_seconds
    metrics = {
        "frames": len(indices),
        "submaps": len(system.multimap),
        "keyframes": len(system.keyframes),
        "parameters": system.parameter_count(),
        "seconds_per_frame": float(np.mean(seconds)) if seconds else None,
    }
    known = system.trajectory.known().numpy()
    if known.sum() >= 3:
        write_tum(run_dir / "trajectory" / "groundtruth.tum", np.asarray(stamps)[known], ground_truth.numpy()[known])
        ate = absolute_trajectory_error(estimated[:, :3, 3].numpy(), ground_truth[:, :3, 3].numpy())
        metrics.update({"ate_rmse_m": ate.rmse, "ate_mean_m": ate.mean, "ate_median_m": ate.median,
                        "ate_max_m": ate.max, "ate_pairs": ate.pairs, "ate_alignment": "rigid (Horn/Umeyama, no scale)"})
    if gt_mesh is not None:
        metrics["gt_mesh"] = str(Path(gt_mesh).resolve())
    atomic_write_json(run_dir / "metrics.json", metrics)
    evaluation = evaluate_trajectory(run_dir)
    if evaluation:
        atomic_write_json(run_dir / "eval.json", evaluation)
    return metrics
