"""Pose maths: quaternion round trips, the paper's constant-velocity model, pixel rays."""

from __future__ import annotations

import math

import torch

from mute_slam.geometry import (backproject, constant_velocity, matrix_to_quaternion, params_to_pose,
                                pixel_rays, pose_gap, pose_to_params, quaternion_to_matrix, rotation_angle)
from mute_slam.structures import Camera


def _random_rotations(n: int) -> torch.Tensor:
    q = torch.nn.functional.normalize(torch.randn(n, 4, generator=torch.Generator().manual_seed(0), dtype=torch.float64), dim=-1)
    return quaternion_to_matrix(q)


def test_quaternion_round_trip():
    rotations = _random_rotations(200)
    assert torch.allclose(quaternion_to_matrix(matrix_to_quaternion(rotations)), rotations, atol=1e-10)
    assert bool((matrix_to_quaternion(rotations)[:, 0] >= 0).all())


def test_constant_velocity_extrapolates_a_uniform_screw_motion():
    step = torch.eye(4, dtype=torch.float64)
    step[:3, :3] = quaternion_to_matrix(torch.tensor([math.cos(0.01), 0.0, math.sin(0.01), 0.0], dtype=torch.float64))
    step[:3, 3] = torch.tensor([0.02, 0.0, 0.01])
    t0 = params_to_pose(torch.tensor([0.9, 0.1, 0.3, 0.2], dtype=torch.float64), torch.tensor([1.0, 2.0, 0.5], dtype=torch.float64))
    t1, t2 = t0 @ step, t0 @ step @ step
    assert torch.allclose(constant_velocity(t1, t0), t2, atol=1e-12)


def test_pose_params_round_trip_and_angle():
    pose = params_to_pose(torch.tensor([0.8, -0.2, 0.5, 0.1]), torch.tensor([0.3, -1.0, 2.0]))
    q, t = pose_to_params(pose)
    assert torch.allclose(params_to_pose(q, t), pose, atol=1e-6)
    turned = pose.clone()
    turned[:3, :3] = pose[:3, :3] @ quaternion_to_matrix(torch.tensor([math.cos(0.05), 0.0, 0.0, math.sin(0.05)]))
    assert abs(float(rotation_angle(pose, turned)) - 0.1) < 1e-4
    turned[:3, 3] += torch.tensor([0.03, 0.0, -0.04])
    translation, degrees = pose_gap(pose, turned)
    assert abs(translation - 0.05) < 1e-6 and abs(degrees - math.degrees(0.1)) < 1e-2


def test_pixel_rays_have_unit_depth_and_back_project_consistently():
    camera = Camera(64, 48, 50.0, 52.0, 31.5, 23.5)
    pose = params_to_pose(torch.tensor([0.9, 0.1, -0.3, 0.2]), torch.tensor([0.5, 0.2, 1.0]))
    uv = torch.tensor([[0, 0], [31, 23], [63, 47]])
    depth = torch.tensor([1.0, 2.0, 3.5])
    points = backproject(uv, depth, camera, pose)
    local = (points - pose[:3, 3]) @ pose[:3, :3]
    assert torch.allclose(local[:, 2], depth, atol=1e-5)
    assert torch.allclose(camera.fx * local[:, 0] / local[:, 2] + camera.cx, uv[:, 0].float(), atol=1e-4)
    origins, directions = pixel_rays(uv, camera, pose)
    assert torch.allclose(origins, pose[:3, 3].expand(3, 3))


def test_camera_projection_inverts_pixel_directions():
    camera = Camera(width=8, height=6, fx=5.0, fy=6.0, cx=3.5, cy=2.5)
    local = camera.pixel_directions() * torch.linspace(0.5, 3.0, 48).reshape(6, 8, 1)
    u, v, z = camera.project(local)
    rows, cols = torch.meshgrid(torch.arange(6.0), torch.arange(8.0), indexing="ij")
    assert torch.allclose(u, cols, atol=1e-5) and torch.allclose(v, rows, atol=1e-5)
    assert torch.allclose(z, torch.linspace(0.5, 3.0, 48).reshape(6, 8))
