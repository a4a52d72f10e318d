"""The synthetic ground truth is the surface of the union of the solids: no faces hidden inside another
solid (against analytic areas, and against the solids' own SDFs on the room)."""

from __future__ import annotations

import math

import numpy as np
import torch
import trimesh

from mute_slam.runtime import ieee_denormals
from mute_slam.synthetic.outer_surface import PROBE, box_faces, outer_triangles
from mute_slam.synthetic.primitives import Boxes, Spheres
from mute_slam.synthetic.scene import build_scene


def _area(triangles: np.ndarray) -> float:
    return 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]),
                                axis=1).sum()


def _normals(triangles: np.ndarray) -> np.ndarray:
    n = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_a_cube_on_a_slab_loses_the_faces_between_them_exactly():
    lo = np.array([[0.0, 0.0, -0.1], [0.5, 0.5, 0.0]])
    hi = np.array([[2.0, 2.0, 0.0], [1.5, 1.5, 1.0]])
    slab, cube = box_faces(lo, hi, 0), box_faces(lo, hi, 1)
    # Slab: 2 x (2 x 2) + 4 x (2 x 0.1), less the cube's 1 x 1 footprint; cube: 6 faces less its bottom.
    assert abs(_area(slab) - (8.8 - 1.0)) < 1e-9 and abs(_area(cube) - 5.0) < 1e-9
    for triangles, box in ((slab, 0), (cube, 1)):
        centres = triangles.mean(1)
        outward = ((centres - (lo[box] + hi[box]) / 2) * _normals(triangles)).sum(1)
        assert (outward > 0).all()  # wound so that normals point out of the box
        probes = torch.from_numpy(centres + PROBE * _normals(triangles))
        assert (Boxes(torch.from_numpy(lo), torch.from_numpy(hi)).sdf(probes) > 0).all()


def test_a_sphere_sunk_halfway_into_a_slab_keeps_its_upper_half():
    boxes = Boxes(torch.tensor([[-1.0, -1.0, -0.5]]), torch.tensor([[1.0, 1.0, 0.0]]))
    spheres = Spheres(torch.tensor([[0.0, 0.0, 0.0]]), torch.tensor([0.3]))

    def distances(points):
        return torch.cat([boxes.distances(points), spheres.distances(points)], dim=1)

    aabbs = torch.cat([boxes.aabbs(), spheres.aabbs()]).double().numpy()
    ball = spheres.meshes()[0]
    slab = box_faces(boxes.lo.double().numpy(), boxes.hi.double().numpy(), 0)
    kept_slab = outer_triangles(slab, _normals(slab), np.array([False, True]), distances, aabbs)
    kept_ball = outer_triangles(ball.triangles, ball.face_normals, np.array([True, False]), distances, aabbs)
    r = 0.3
    assert abs(_area(kept_slab) - (2 * 4 + 8 * 0.5 - math.pi * r**2)) < 2e-3
    assert abs(_area(kept_ball) - 2 * math.pi * r**2) < 2e-3
    assert kept_ball.reshape(-1, 3)[:, 2].min() > -0.006  # boundary within the 5 mm split size


def test_room_ground_truth_is_every_visible_surface_and_nothing_inside_a_solid():
    scene = build_scene("room", seed=0)
    mesh = scene.mesh()
    points, faces = trimesh.sample.sample_surface(mesh, 50_000, seed=0)
    probes = torch.from_numpy(points + PROBE * mesh.face_normals[faces])
    assert (scene.sdf(probes) > -1e-4).all()
    # The primitives' own meshes, where the surface is not inside another solid, are all kept.
    parts = trimesh.util.concatenate([p for group, _ in scene._groups() for p in group.meshes()])
    points, faces = trimesh.sample.sample_surface(parts, 50_000, seed=1)
    outside = (scene.sdf(torch.from_numpy(points + 2 * PROBE * parts.face_normals[faces])) > 0).numpy()
    assert 0.9 < outside.mean() < 0.99  # the room's solids hide some of their faces in one another
    with ieee_denormals():  # trimesh's nearest-point search crashes under flush-to-zero, as cKDTree does
        _, gap, _ = trimesh.proximity.closest_point(mesh, points[outside][:2000])
    assert gap.max() < 1e-4
    assert abs(mesh.area - outside.mean() * parts.area) < 0.01 * mesh.area
