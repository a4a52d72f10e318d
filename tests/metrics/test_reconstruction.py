"""Reconstruction metrics, culling and Depth L1 on constructed meshes with known answers."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import trimesh

from mute_slam.metrics.culling import View, cull_mesh
from mute_slam.metrics.depth_l1 import VIEW_CAMERA, depth_l1, look_rotation, render_depth
from mute_slam.metrics.reconstruction import reconstruction_metrics
from mute_slam.structures import Camera


def sphere(radius: float) -> trimesh.Trimesh:
    return trimesh.creation.icosphere(subdivisions=5, radius=radius)


def test_concentric_spheres_one_centimetre_apart():
    result = reconstruction_metrics(sphere(0.31), sphere(0.30), samples=100_000, seed=0)
    # Sample spacing (~2 mm) adds a little to the 1 cm radial gap in a nearest-sample distance.
    assert result.accuracy_m == pytest.approx(0.01, abs=0.001)
    assert result.completion_m == pytest.approx(0.01, abs=0.001)
    assert result.completion_ratio_5cm == 1.0
    assert result.completion_ratio_1cm < 0.05


def test_same_mesh_is_perfect_and_a_missing_half_hurts_completion_only():
    gt = sphere(0.3)
    assert reconstruction_metrics(gt, gt, samples=50_000).completion_ratio_1cm > 0.99
    half = gt.copy()
    half.update_faces(half.triangles_center[:, 0] > 0)
    result = reconstruction_metrics(half, gt, samples=50_000)
    assert result.accuracy_m < 0.003
    assert result.completion_m > 0.05 and result.completion_ratio_5cm == pytest.approx(0.6, abs=0.1)


def _triangle(centre):
    return np.asarray(centre) + np.array([[-0.02, -0.02, 0], [0.02, -0.02, 0], [0, 0.02, 0]])


def test_culling_drops_faces_behind_the_wall_and_outside_every_frustum():
    camera = Camera(64, 48, 40.0, 40.0, 31.5, 23.5)
    wall = np.full((48, 64), 2.0)  # the recorded depth: a wall 2 m in front of the camera
    view = View(camera, np.eye(4), wall)
    parts = {"in front": (0.1, 0.0, 1.5), "on the wall": (0.0, 0.1, 2.03), "behind": (0.0, 0.0, 3.0),
             "outside": (5.0, 0.0, 1.5), "behind camera": (0.0, 0.0, -1.0)}
    vertices = np.concatenate([_triangle(c) for c in parts.values()])
    faces = np.arange(len(vertices)).reshape(-1, 3)
    culled = cull_mesh(trimesh.Trimesh(vertices, faces, process=False), [view], tolerance=0.06)
    kept_z = sorted(np.round(culled.triangles_center[:, 2], 2).tolist())
    assert kept_z == [1.5, 2.03]
    assert np.all(np.abs(culled.triangles_center[:, 0]) < 1.0)
    # A second camera turned to face the "outside" triangle sees it.
    turned = np.eye(4)
    turned[:3, 3] = [5.0, 0.0, 0.0]
    second = View(camera, turned, wall)
    assert len(cull_mesh(trimesh.Trimesh(vertices, faces, process=False), [view, second]).faces) == 3


def test_depth_l1_zero_for_the_same_mesh_and_known_for_a_scaled_copy():
    gt = sphere(2.0)
    assert depth_l1(gt, gt, views=5, seed=0) == 0.0
    # From the centre (shrink 0) every ray of the 1 % larger sphere is 1 % longer: L1 = 1 % of the mean depth.
    scaled = gt.copy()
    scaled.apply_scale(1.01)
    mean_depth = render_depth(gt, np.eye(4), VIEW_CAMERA).mean()
    assert depth_l1(scaled, gt, views=5, seed=0, shrink=0.0) == pytest.approx(0.01 * mean_depth, rel=0.02)
    # ...and the depth of a sphere of radius r seen from its centre is r times the ray's z component.
    directions = VIEW_CAMERA.pixel_directions().reshape(-1, 3).double().numpy()
    assert mean_depth == pytest.approx(2.0 * np.mean(1.0 / np.linalg.norm(directions, axis=1)), rel=0.005)


def test_depth_l1_over_observed_ground_truth_leaves_out_what_no_camera_saw():
    """A hole where no camera looked costs its whole depth over all pixels, and nothing over the observed ones."""
    gt = sphere(2.0)
    cap = gt.triangles_center[:, 0] > 1.6  # a cap around +x: the part no camera saw
    holed = gt.copy()
    holed.update_faces(~cap)
    camera = Camera(64, 48, 40.0, 40.0, 31.5, 23.5)
    # Cameras at the centre looking along -x, +-y, +-z: together they see all but the +x side.
    poses = []
    for forward in ([-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]):
        pose = np.eye(4)
        pose[:3, :3] = look_rotation(np.array(forward, dtype=float))
        poses.append(pose)
    cameras = [View(camera, pose, render_depth(gt, pose, camera)) for pose in poses]
    assert depth_l1(holed, gt, views=20, seed=0) > 0.01  # views into the hole see 2 m of missing depth
    assert depth_l1(holed, gt, views=20, seed=0, observed_by=cameras) < 1e-9


def test_culling_splits_large_faces_so_a_partly_seen_wall_stays():
    camera = Camera(64, 48, 40.0, 40.0, 31.5, 23.5)
    view = View(camera, np.eye(4), np.full((48, 64), 2.0))
    # One 20 m x 20 m wall of two triangles at z = 2: every vertex is outside the frustum.
    wall = trimesh.Trimesh([[-10, -10, 2], [10, -10, 2], [10, 10, 2], [-10, 10, 2]], [[0, 1, 2], [0, 2, 3]])
    assert len(cull_mesh(wall, [view], max_edge=None).faces) == 0
    culled = cull_mesh(wall, [view], max_edge=0.05)
    # What remains is the seen patch, about the frustum's 3.2 m x 2.4 m footprint at 2 m.
    assert culled.area == pytest.approx(3.2 * 2.4, rel=0.1)


def test_metrics_survive_flush_to_zero_on_the_synthetic_room():
    # mute_slam turns flush-to-zero on at import; scipy's cKDTree segfaulted building a tree of 200k samples
    # of the synthetic room's mesh with it on. A subprocess, so a crash fails this test, not the whole run.
    script = (
        "import mute_slam, torch\n"
        "from mute_slam.synthetic.scene import build_room\n"
        "from mute_slam.metrics.reconstruction import reconstruction_metrics\n"
        "assert torch.set_flush_denormal(True)\n"
        "room = build_room(0).mesh()\n"
        "print(reconstruction_metrics(room, room, samples=200_000, seed=1).completion_ratio_5cm)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=False)
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    assert float(done.stdout.strip()) > 0.99
