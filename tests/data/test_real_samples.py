"""Loaders on real benchmark samples: their intrinsics and poses explain the measured depth."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from mute_slam.data import ReplicaDataset, TUMDataset
from tests.conftest import require_data
from tests.data.reprojection import reprojection_error


@pytest.fixture(scope="module")
def tum():
    return TUMDataset(require_data("tum_fr1_xyz_37"))


@pytest.fixture(scope="module")
def replica():
    return ReplicaDataset(require_data("replica_office0_4frames") / "office0")


def _stamps(path):
    return np.array([float(line.split()[0]) for line in path.read_text().splitlines() if not line.startswith("#")])


def _associate_py(first, second, max_difference):
    """TUM's associate.py, literally: every pair within the tolerance, closest first, each stamp once."""
    potential = sorted((abs(a - b), a, b) for a in first for b in second if abs(a - b) < max_difference)
    matches, free_first, free_second = [], set(first), set(second)
    for _, a, b in potential:
        if a in free_first and b in free_second:
            free_first.remove(a)
            free_second.remove(b)
            matches.append((a, b))
    return sorted(matches)


def test_tum_association_is_associate_py_one_to_one(tum):
    root = require_data("tum_fr1_xyz_37")
    rgb, depth = _stamps(root / "rgb.txt"), _stamps(root / "depth.txt")
    expected = _associate_py(rgb, depth, 0.02)
    assert 30 <= len(expected) < 37  # nearest-stamp pairing would give a depth image to two frames here
    names = {float(p.stem): p for p in (root / "depth").iterdir()}
    got = [(tum.timestamps[i], float(tum.depth_paths[i].stem)) for i in range(len(tum))]
    assert np.allclose(got, expected, rtol=0, atol=1e-6)
    assert len({p.name for p in tum.depth_paths}) == len(tum)  # no depth image used twice
    assert all(names[d] == p for (_, d), p in zip(got, tum.depth_paths))
    assert tum[0].timestamp == pytest.approx(1305031102.175304, abs=1e-6)
    assert tum.camera.fx == pytest.approx(517.3) and tum.distortion is not None  # freiburg1 from the folder name


def test_tum_tighter_tolerance_drops_exactly_the_far_pairs():
    root = require_data("tum_fr1_xyz_37")
    rgb, depth = _stamps(root / "rgb.txt"), _stamps(root / "depth.txt")
    tolerance = 0.012
    expected = [a for a, _ in _associate_py(rgb, depth, tolerance)]
    tight = TUMDataset(root, max_dt_depth=tolerance)
    assert 0 < len(expected) < len(TUMDataset(root))
    assert [tight[i].timestamp for i in range(len(tight))] == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("i, j", [(0, 10), (0, 31)])
def test_tum_depth_reprojects_with_gt_poses(tum, i, j):
    a, b = tum[i], tum[j]
    error = reprojection_error(a, b, a.pose.double().numpy(), b.pose.double().numpy())
    identity = reprojection_error(a, b, np.eye(4), np.eye(4))
    assert error < 0.02
    assert identity > 3 * error


def test_tum_resize_and_crop_keep_geometry_consistent():
    tum = TUMDataset(require_data("tum_fr1_xyz_37"), resize=(512, 384), crop_edge=8)
    a, b = tum[0], tum[20]
    assert (a.camera.width, a.camera.height) == (496, 368)
    assert a.camera.fx == pytest.approx(517.3 * 0.8)
    assert reprojection_error(a, b, a.pose.double().numpy(), b.pose.double().numpy(), step=2) < 0.02


def test_replica_reads_intrinsics_and_scale_from_parent_cam_params(replica):
    assert len(replica) == 4
    assert (replica.camera.width, replica.camera.height, replica.camera.cx) == (1200, 680, 599.5)
    assert replica.depth_scale == 6553.5
    depth = replica[0].depth
    assert 1.0 < float(depth[depth > 0].min()) and float(depth.max()) < 3.7  # README: 1.06-3.63 m


def test_replica_depth_reprojects_with_gt_poses(replica):
    a, b = replica[0], replica[3]
    error = reprojection_error(a, b, a.pose.double().numpy(), b.pose.double().numpy(), step=8)
    identity = reprojection_error(a, b, np.eye(4), np.eye(4), step=8)
    assert error < 0.005  # README: 0.6 mm
    assert identity > 0.02


def test_replica_depth_lands_on_gt_mesh(replica):
    mesh = trimesh.load(replica.gt_mesh_path, process=False)
    frame = replica[2]
    cam = frame.camera
    rng = np.random.default_rng(0)
    v = rng.integers(0, cam.height, 3000)
    u = rng.integers(0, cam.width, 3000)
    z = frame.depth.numpy()[v, u]
    u, v, z = u[z > 0], v[z > 0], z[z > 0]
    local = np.stack([(u - cam.cx) / cam.fx * z, (v - cam.cy) / cam.fy * z, z, np.ones_like(z)])
    world = (frame.pose.double().numpy() @ local)[:3].T
    _, distance, _ = trimesh.proximity.closest_point(mesh, world)
    assert np.median(distance) < 0.01  # a 50k-face decimated mesh: millimetre- to centimetre-level agreement
    unposed = local[:3].T  # the same points left in camera coordinates
    assert np.median(trimesh.proximity.closest_point(mesh, unposed)[1]) > 0.05
