"""What a finished run writes into its run folder: trajectories (TUM format), metrics.json and eval.json.

The one writer of a run's outputs: ATE is computed here once (by
:func:`mute_slam.metrics.trajectory_report.trajectory_report`, pairing by time stamp) for both JSON files.
"""

from __future__ import annotations

import resource
import sys
import warnings
from pathlib import Path

import numpy as np

from mute_slam.atomic import atomic_write_json
from mute_slam.errors import DataWarning
from mute_slam.loops import SLAMLoop
from mute_slam.metrics.trajectory_report import trajectory_report
from mute_slam.runs import FAILED_MARKER
from mute_slam.state import SLAMState
from mute_slam.trajectory_io import write_tum


def run_folder(trainer) -> Path | None:
    """The run folder is the logger's; a Trainer without a logger (library use, tests) has none, and
    only the global-zero process writes."""
    if trainer is None or not (trainer.loggers and trainer.log_dir and trainer.is_global_zero):
        return None
    return Path(trainer.log_dir)


def peak_rss_mb() -> float:
    """This process's peak resident memory so far (the run's, in a ``mute-slam fit`` process)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes on macOS, KiB on Linux


def write_run_outputs(run_dir: str | Path, state: SLAMState, loop: SLAMLoop, gt_mesh: Path | None = None,
                      status: str = "finished", extra: dict | None = None) -> dict:
    """Write ``trajectory/estimated.tum`` first (small and the most valuable), and with ground truth
    ``trajectory/groundtruth.tum``, ``trajectory/trajectory.png`` and ``eval.json`` (ATE and its protocol);
    then ``metrics.json`` (``status``, counts, time per frame, peak memory, the same ATE, and ``extra``, e.g. a
    realtime replay's dropped frames). Returns the metrics."""
    run_dir = Path(run_dir)
    trajectory = run_dir / "trajectory"
    indices, stamps, estimated, ground_truth = state.trajectory.arrays()
    write_tum(trajectory / "estimated.tum", stamps, estimated.numpy())
    seconds = loop.frame_seconds
    metrics = {
        "status": status,
        "frames": len(indices),
        "submaps": len(state.scene.multimap),
        "keyframes": len(state.keyframes),
        "parameters": state.scene.parameter_count(),
        "seconds_per_frame": float(np.mean(seconds)) if seconds else None,
        "peak_rss_mb": peak_rss_mb(),
        "tracking_lost_frames": len(loop.tracking_watch.lost_frames),
        "relocalised_frames": len(loop.relocaliser.relocalised),
        "loop_edges": len(state.loop_edges),
        "loop_closures": loop.loop_closer.closures,
    }
    known = state.trajectory.known().numpy()
    if known.sum() >= 3:
        gt_stamps, gt = np.asarray(stamps)[known], ground_truth.numpy()[known]
        write_tum(trajectory / "groundtruth.tum", gt_stamps, gt)
        evaluation = trajectory_report(stamps, estimated.numpy(), gt_stamps, gt, trajectory / "trajectory.png")
        atomic_write_json(run_dir / "eval.json", evaluation)
        metrics.update(evaluation)
    elif known.any():
        warnings.warn(f"ATE needs 3 frames with a finite ground-truth pose, the run has {int(known.sum())} (of "
                      f"{len(known)} frames): no eval.json", DataWarning, stacklevel=2)
    if gt_mesh is not None:
        metrics["gt_mesh"] = str(Path(gt_mesh).resolve())
    metrics.update(extra or {})
    atomic_write_json(run_dir / "metrics.json", metrics)
    if status in ("finished", "stopped"):
        (run_dir / FAILED_MARKER).unlink(missing_ok=True)  # a resumed run that finishes is no longer failed
    return metrics
