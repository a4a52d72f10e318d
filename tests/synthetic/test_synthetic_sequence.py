"""Synthetic sequences on disk: Replica layout, determinism, read-back and an independent reader."""

from __future__ import annotations

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest
import torch
import trimesh

from mute_slam.data import ReplicaDataset, SyntheticDataset
from mute_slam.runtime import ieee_denormals
from mute_slam.synthetic.scene import build_scene
from mute_slam.synthetic.sequence import MESH_VERSION, SequenceSpec, mesh_is_current, render_sequence, write_sequence

SMALL = SequenceSpec("room", frames=4, width=64, height=48, seed=3, noise=True)


def test_same_seed_gives_the_same_bytes(tmp_path):
    a, b = write_sequence(SMALL, tmp_path / "a"), write_sequence(SMALL, tmp_path / "b")
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert len(files) == 4 * 2 + 4
    for rel in files:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    other = write_sequence(SequenceSpec("room", 4, 64, 48, seed=4), tmp_path / "c")
    assert (other / "results/depth000002.png").read_bytes() != (a / "results/depth000002.png").read_bytes()


def test_written_sequence_reads_back_as_the_rendered_frames(tmp_path):
    out = write_sequence(SMALL, tmp_path / "seq")
    dataset = ReplicaDataset(out)
    assert len(dataset) == 4 and dataset.camera == SMALL.camera and dataset.gt_mesh_path == out / "mesh.ply"
    for (i, rgb, depth, pose), frame in zip(render_sequence(SMALL), dataset):
        assert frame.index == i
        assert torch.allclose(frame.pose, torch.from_numpy(pose).float(), atol=1e-7)
        # Depth is stored as uint16 at 6553.5 per metre: read back within half a step.
        assert float((frame.depth - depth).abs().max()) <= 0.5 / 6553.5 + 1e-6
        # Colour goes through JPEG (quality 95), as in the Replica layout.
        assert float((frame.rgb - rgb).abs().mean()) < 0.02


def test_replica_layout_files(tmp_path):
    out = write_sequence(SMALL, tmp_path / "seq")
    params = json.loads((out / "cam_params.json").read_text())["camera"]
    assert set(params) == {"w", "h", "fx", "fy", "cx", "cy", "scale"} and params["scale"] == 6553.5
    assert len((out / "traj.txt").read_text().split("\n")[0].split()) == 16
    depth = cv2.imread(str(out / "results/depth000000.png"), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.uint16 and depth.shape == (48, 64)


def test_existing_output_is_not_overwritten_by_default(tmp_path):
    out = write_sequence(SMALL, tmp_path / "seq")
    before = (out / "traj.txt").read_bytes()
    with pytest.raises(FileExistsError, match="not empty"):
        write_sequence(SequenceSpec("room", 2, 32, 24), out)
    assert (out / "traj.txt").read_bytes() == before


def test_synthetic_dataset_is_cached(tmp_path):
    first = SyntheticDataset("room", frames=3, width=32, height=24, root=tmp_path)
    stamp = (first.root / "sequence.json").stat().st_mtime_ns
    second = SyntheticDataset("room", frames=3, width=32, height=24, root=tmp_path, max_frames=2)
    assert second.root == first.root and (second.root / "sequence.json").stat().st_mtime_ns == stamp
    assert len(second) == 2 and second[1].pose is not None


def test_a_cached_sequence_with_an_older_ground_truth_gets_the_current_mesh_only(tmp_path):
    first = SyntheticDataset("room", frames=2, width=32, height=24, root=tmp_path)
    description = json.loads((first.root / "sequence.json").read_text())
    assert description["mesh_version"] == MESH_VERSION
    del description["mesh_version"]  # as an older version wrote it, with its mesh
    (first.root / "sequence.json").write_text(json.dumps(description))
    (first.root / "mesh.ply").write_bytes(trimesh.creation.box().export(file_type="ply"))
    frame = (first.root / "results" / "frame000000.jpg").stat().st_mtime_ns
    second = SyntheticDataset("room", frames=2, width=32, height=24, root=tmp_path)
    mesh = trimesh.load(second.gt_mesh_path)
    assert abs(mesh.area - build_scene("room", 0).mesh().area) < 1e-6 and mesh_is_current(second.root)
    assert (second.root / "results" / "frame000000.jpg").stat().st_mtime_ns == frame  # frames not rendered again


def _independent_replica_points(folder, every=10):
    """Back-projected world points of a Replica-layout folder, read with nothing but OpenCV and NumPy."""
    cam = json.loads((folder / "cam_params.json").read_text())["camera"]
    poses = np.loadtxt(folder / "traj.txt").reshape(-1, 4, 4)
    v, u = np.mgrid[0 : cam["h"], 0 : cam["w"]]
    points = []
    for i in range(0, len(poses), every):
        z = cv2.imread(str(folder / "results" / f"depth{i:06d}.png"), cv2.IMREAD_UNCHANGED) / cam["scale"]
        valid = z > 0
        local = np.stack([(u - cam["cx"]) / cam["fx"] * z, (v - cam["cy"]) / cam["fy"] * z, z], -1)[valid]
        points.append(local @ poses[i][:3, :3].T + poses[i][:3, 3])
    return np.concatenate(points)


def test_synth_command_output_lands_on_its_gt_mesh(tmp_path):
    out = tmp_path / "room"
    subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "synth", "--scene", "room", "--out", str(out), "--frames", "100",
         "--width", "80", "--height", "60"],
        check=True, capture_output=True, text=True,
    )
    points = _independent_replica_points(out)
    sample = points[np.random.default_rng(0).choice(len(points), 3000, replace=False)]
    mesh = trimesh.load(out / "mesh.ply")
    with ieee_denormals():  # trimesh's nearest-point search can crash under flush-to-zero, as cKDTree does
        _, distance, _ = trimesh.proximity.closest_point(mesh, sample)
    # Sensor noise is on (std ~1-10 mm over 1-4 m): the bulk lies within a centimetre of the surface.
    assert np.median(distance) < 0.005 and np.quantile(distance, 0.95) < 0.03


def test_synth_command_rejects_bad_options(tmp_path):
    run = subprocess.run([sys.executable, "-m", "mute_slam.cli", "synth", "--out", str(tmp_path / "x"),
                          "--frames", "0"], capture_output=True, text=True)
    assert run.returncode == 2 and "--frames must be >= 1" in run.stderr
