"""`mute-slam fit` end to end on a short synthetic sequence: outputs and an ATE bound a broken tracker fails."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from conftest import REPO
from mute_slam.metrics import absolute_trajectory_error
from mute_slam.trajectory_io import read_tum


def test_fit_tracks_a_short_synthetic_sequence(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
         "--data.max_frames", "12", "--data.root", str(tmp_path / "cache"), "--model.mapping.first_iters", "60",
         "--trainer.logger.init_args.save_dir", str(tmp_path / "runs")],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    last = run.stdout.strip().splitlines()[-1]
    assert last.startswith("run folder: ")
    folder = tmp_path / last.removeprefix("run folder: ")
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["frames"] == 12 and metrics["submaps"] >= 1 and metrics["parameters"] > 0
    assert (folder / "config.yaml").is_file()
    stamps, estimated = read_tum(folder / "trajectory" / "estimated.tum")
    gt_stamps, ground_truth = read_tum(folder / "trajectory" / "groundtruth.tum")
    assert np.array_equal(stamps, np.arange(12)) and np.array_equal(gt_stamps, stamps)
    ate = absolute_trajectory_error(estimated[:, :3, 3], ground_truth[:, :3, 3]).rmse
    assert abs(ate - metrics["ate_rmse_m"]) < 1e-6
    # Without tracking (zero iterations) constant velocity from the first pose never moves: the camera's
    # own 2 cm-per-frame motion is then the error. The tracker must do far better than that.
    untracked = absolute_trajectory_error(np.repeat(ground_truth[:1, :3, 3], 12, 0), ground_truth[:, :3, 3]).rmse
    bound = 0.015
    assert untracked > bound, untracked
    assert ate < bound, (ate, untracked)
