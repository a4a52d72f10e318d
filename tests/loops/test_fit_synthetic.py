"""`mute-slam fit` end to end on a short synthetic sequence: outputs, an ATE bound a broken tracker fails,
a mesh close to the ground truth inside the observed region, and `mute-slam eval` on the run folder."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from conftest import REPO
from mute_slam.data import SyntheticDataset
from mute_slam.evaluation import observing_views
from mute_slam.metrics import absolute_trajectory_error
from mute_slam.metrics.culling import seen_vertices
from mute_slam.runtime import ieee_denormals
from mute_slam.trajectory_io import read_tum

FRAMES = 12


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fit")
    done = subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
         "--data.max_frames", str(FRAMES), "--data.root", str(tmp / "cache"), "--model.mapping.first_iters", "60",
         "--trainer.logger.init_args.save_dir", str(tmp / "runs")],
        capture_output=True, text=True, cwd=tmp,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    last = done.stdout.strip().splitlines()[-1]
    assert last.startswith("run folder: ")
    return tmp / last.removeprefix("run folder: "), tmp / "cache"


def test_fit_tracks_a_short_synthetic_sequence(run):
    folder, _ = run
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["frames"] == FRAMES and metrics["submaps"] >= 1 and metrics["parameters"] > 0
    assert (folder / "config.yaml").is_file()
    stamps, estimated = read_tum(folder / "trajectory" / "estimated.tum")
    gt_stamps, ground_truth = read_tum(folder / "trajectory" / "groundtruth.tum")
    assert np.array_equal(stamps, np.arange(FRAMES)) and np.array_equal(gt_stamps, stamps)
    ate = absolute_trajectory_error(estimated[:, :3, 3], ground_truth[:, :3, 3]).rmse
    assert abs(ate - metrics["ate_rmse_m"]) < 1e-6
    # The trajectory part of the evaluation runs at the end of fit.
    assert json.loads((folder / "eval.json").read_text())["ate_rmse_m"] == pytest.approx(ate, abs=1e-6)
    assert (folder / "trajectory" / "trajectory.png").stat().st_size > 10_000
    # Without tracking (zero iterations) constant velocity from the first pose never moves: the camera's
    # own 2 cm-per-frame motion is then the error. The tracker must do far better than that.
    untracked = absolute_trajectory_error(np.repeat(ground_truth[:1, :3, 3], FRAMES, 0), ground_truth[:, :3, 3]).rmse
    bound = 0.015
    assert untracked > bound, untracked
    assert ate < bound, (ate, untracked)


def test_final_mesh_is_close_to_ground_truth_and_only_where_observed(run):
    folder, _ = run
    mesh = trimesh.load(folder / "mesh" / "final.ply", process=False)
    gt_path = Path(json.loads((folder / "metrics.json").read_text())["gt_mesh"])
    gt = trimesh.load(gt_path, process=False)
    assert len(mesh.faces) > 1000 and mesh.visual.vertex_colors.shape == (len(mesh.vertices), 4)
    points = mesh.vertices[np.random.default_rng(0).choice(len(mesh.vertices), 3000, replace=False)]
    with ieee_denormals():  # trimesh's nearest-point search can crash under flush-to-zero, as cKDTree does
        distance = trimesh.proximity.closest_point(gt, points)[1]
    assert distance.mean() < 0.03 and np.median(distance) < 0.01
    # No face outside every camera's frustum, and nearly all seen (not more than 10 cm behind the measured
    # depth); the few others are occluded surface next to seen surface (behind a box, say).
    data = SyntheticDataset("room", 200, 320, 240, root=run[1], max_frames=FRAMES)
    views = observing_views(data, 1)
    in_frustum = seen_vertices(mesh.vertices, views, tolerance=np.inf)
    assert in_frustum[mesh.faces].any(axis=1).mean() > 0.995
    seen = seen_vertices(mesh.vertices, views, tolerance=0.1)
    assert seen[mesh.faces].any(axis=1).mean() > 0.95
    submaps = sorted(folder.glob("mesh/final_submap_*.ply"))
    assert sum(len(trimesh.load(p, process=False).faces) for p in submaps) == len(mesh.faces)


def test_eval_command_reports_reconstruction_metrics(run):
    folder, _ = run
    done = subprocess.run([sys.executable, "-m", "mute_slam.cli", "eval", str(folder), "--samples", "50000",
                           "--depth-views", "20", "--cull-every", "4"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Accuracy" in done.stdout and "ATE RMSE" in done.stdout
    results = json.loads((folder / "eval.json").read_text())
    assert 0 < results["accuracy_m"] < 0.03
    assert 0 < results["completion_m"] < 0.3 and 0.3 < results["completion_ratio_5cm"] <= 1.0
    assert results["completion_ratio_1cm"] < results["completion_ratio_5cm"]
    assert 0 < results["depth_l1_m"] < 0.5
    assert results["reconstruction_protocol"]["samples_per_mesh"] == 50000


def test_tensorboard_events_hold_the_monitor_scalars_images_and_mesh(run):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    folder, _ = run
    events = EventAccumulator(str(folder), size_guidance={"scalars": 0, "images": 0, "tensors": 0})
    events.Reload()
    tags = events.Tags()

    def steps(tag):
        return [e.step for e in events.Scalars(tag)]

    every_frame = list(range(FRAMES))
    for tag in ("map/submaps", "map/keyframes", "map/parameters", "time/seconds_per_frame", "error/translation_m"):
        assert steps(tag) == every_frame, tag
    assert steps("error/ate_rmse_m") == every_frame[2:]  # from the third pose on (alignment needs three)
    assert steps("tracking/loss_last") == every_frame[1:]  # frame 0 is not tracked (it starts at ground truth)
    assert steps("mapping/loss_last") == [0, 5, 10]  # mapping every 5 frames
    first, last = events.Scalars("tracking/loss_first"), events.Scalars("tracking/loss_min")
    assert all(b.value <= a.value for a, b in zip(first, last))  # the best pose is never worse than the start
    assert [e.step for e in events.Images("images/frame")] == [0, 10]
    assert [e.step for e in events.Images("images/trajectory")][-1] == FRAMES - 1
    assert {"mesh/final_VERTEX", "mesh/final_FACE", "mesh/final_COLOR"} <= set(tags["tensors"])


def test_tensorboard_frame_panel_is_six_labelled_tiles_with_colour_bars(run):
    import cv2
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from mute_slam.callbacks.tensorboard_monitor import LABEL_HEIGHT, colorize

    folder, _ = run
    events = EventAccumulator(str(folder), size_guidance={"images": 0})
    events.Reload()
    encoded = np.frombuffer(events.Images("images/frame")[-1].encoded_image_string, np.uint8)
    panel = cv2.cvtColor(cv2.imdecode(encoded, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB).astype(int)
    width = panel.shape[1] // 3
    row = panel.shape[0] // 2
    height = row - 3 * LABEL_HEIGHT  # a title strip above each image, a colour-bar strip below
    assert panel.shape[1] == 3 * width and height == round(width * 240 / 320)

    def image(r, c):
        return panel[r * row + LABEL_HEIGHT: r * row + LABEL_HEIGHT + height, c * width: (c + 1) * width]

    def bar(r, c):
        return panel[r * row + LABEL_HEIGHT + height + 2: r * row + LABEL_HEIGHT + height + 2 + LABEL_HEIGHT // 2,
                     c * width: (c + 1) * width]

    # The map renders the frame it was built from: the rendered tile looks like the input (JPEG-close).
    assert np.abs(image(0, 1) - image(0, 0)).mean() < 25
    ramp = colorize(np.linspace(1e-3, 1.0, width, dtype=np.float32)[None], 1.0)[0].astype(int)
    for c in range(3):  # under each depth and error tile its colour map, low to high
        assert np.abs(bar(1, c)[2] - ramp).mean() < 12
    assert np.abs(bar(0, 0)).max() == 0  # the colour images have no bar
    assert np.abs(bar(0, 2)[2] - ramp).mean() < 12  # the RGB error has one


def test_mesh_command_rebuilds_the_map_from_the_last_checkpoint(run, tmp_path):
    folder, _ = run
    out = tmp_path / "from_ckpt.ply"
    callbacks = yaml.safe_load((folder / "config.yaml").read_text())["trainer"]["callbacks"]
    voxel = next(c["init_args"]["voxel"] for c in callbacks if c["class_path"].endswith("MeshCheckpoint"))
    done = subprocess.run([sys.executable, "-m", "mute_slam.cli", "mesh", "--ckpt",
                           str(folder / "checkpoints" / "last.ckpt"), "--voxel", str(voxel), "--out", str(out)],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    rebuilt = trimesh.load(out, process=False)
    final = trimesh.load(folder / "mesh" / "final.ply", process=False)
    # The same map, the same grid: the same surface as the run's own final mesh.
    assert len(rebuilt.faces) == len(final.faces)
    assert np.abs(np.sort(rebuilt.vertices, axis=0) - np.sort(final.vertices, axis=0)).max() < 1e-5
