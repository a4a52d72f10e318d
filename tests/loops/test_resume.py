"""A `fit` killed with SIGKILL part-way through resumes from `last.ckpt` and ends where an uninterrupted run ends."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np

from conftest import REPO
from mute_slam.trajectory_io import read_tum

FRAMES = 12
CALLBACKS = """trainer:
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.TensorBoardMonitor
      init_args: {image_every: 3, render_width: 32}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 2, keep: 1}
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 4, voxel: 0.1, per_submap: false}
"""


def _command(tmp, runs, *extra):
    return [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
            "--config", str(tmp / "callbacks.yaml"), "--data.frames", str(FRAMES), "--data.width", "80",
            "--data.height", "60", "--data.root", str(tmp / "cache"), "--model.mapping.first_iters", "10",
            "--model.tracking.iters", "4", "--model.mapping.iters", "4", "--model.bundle_adjustment.every", "6",
            "--model.bundle_adjustment.min_keyframes", "2", "--trainer.logger.init_args.save_dir", str(runs), *extra]


# One thread: the documented reproducible mode (a run and its resumed twin must agree to the last bit).
ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def _finish(command, cwd):
    done = subprocess.run(command, capture_output=True, text=True, cwd=cwd, check=False, env=ENV)
    assert done.returncode == 0, done.stderr[-3000:]
    return cwd / done.stdout.strip().splitlines()[-1].removeprefix("run folder: "), done.stdout


def _tensorboard_steps(folder, kind: str, tag: str) -> list[int]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(folder), size_guidance={"scalars": 0, "images": 0})
    events.Reload()
    return [e.step for e in getattr(events, kind)(tag)]


def test_sigkill_then_resume_matches_an_uninterrupted_run(tmp_path):
    (tmp_path / "callbacks.yaml").write_text(CALLBACKS)
    reference, _ = _finish(_command(tmp_path, tmp_path / "reference"), tmp_path)

    runs = tmp_path / "runs"
    process = subprocess.Popen(_command(tmp_path, runs), cwd=tmp_path, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, env=ENV)
    checkpoints = runs / "synthetic" / "version_0" / "checkpoints"
    deadline = time.time() + 300

    def newest_frame():
        return max((int(p.stem.removeprefix("frame_")) for p in checkpoints.glob("frame_*.ckpt")), default=-1)

    while newest_frame() < 5:
        assert process.poll() is None and time.time() < deadline, "the run ended before it could be killed"
        time.sleep(0.02)
    os.kill(process.pid, signal.SIGKILL)
    assert process.wait() == -signal.SIGKILL
    assert not (checkpoints.parent / "metrics.json").exists()  # killed part-way, not finished

    killed_at = newest_frame()
    resumed, out = _finish(_command(tmp_path, runs, "--ckpt_path", "last"), tmp_path)
    assert resumed == checkpoints.parent  # the same run folder continues
    # The bar counts the sequence's frames from where the checkpoint left off, with no epoch or version.
    assert f"Frames: " in out and f"{killed_at + 1}/{FRAMES}" in out and "v_num" not in out and "Epoch" not in out
    # TensorBoard: what the killed run logged after its checkpoint is purged, so curves continue cleanly.
    assert len(list(resumed.glob("events.out.tfevents.*"))) == 2
    assert _tensorboard_steps(resumed, "Scalars", "map/submaps") == list(range(FRAMES))
    assert _tensorboard_steps(resumed, "Images", "images/frame") == [0, 3, 6, 9]
    assert sorted(p.name for p in (runs / "synthetic").iterdir()) == ["version_0"]
    assert not list(checkpoints.glob(".*"))  # the temporary file of a write the kill interrupted is gone
    meshes = sorted(p.name for p in (resumed / "mesh").iterdir())
    assert meshes == ["final.ply", "frame_00003.ply", "frame_00007.ply", "frame_00011.ply"]
    metrics = json.loads((resumed / "metrics.json").read_text())
    assert metrics["frames"] == FRAMES

    stamps, poses = read_tum(resumed / "trajectory" / "estimated.tum")
    ref_stamps, ref_poses = read_tum(reference / "trajectory" / "estimated.tum")
    assert np.array_equal(stamps, np.arange(FRAMES)) and np.array_equal(ref_stamps, stamps)
    # Same seed, restored random-number and optimiser state, one thread: the continuation repeats the
    # computation exactly (the TUM files hold 9 decimals; they are equal to the last one).
    assert np.array_equal(poses, ref_poses), np.abs(poses[:, :3, 3] - ref_poses[:, :3, 3]).max()
