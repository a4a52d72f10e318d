"""Pose maths (camera-to-world, OpenCV axes) and pixel rays."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from mute_slam.structures import Camera


def quaternion_to_matrix(q: torch.Tensor) -> torch.Tensor:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) ``[w, x, y, z]`` (normalised here)."""
    w, x, y, z = F.normalize(q, dim=-1).unbind(-1)
    return torch.stack(
        [
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ],
        dim=-1,
    ).reshape(*q.shape[:-1], 3, 3)


def matrix_to_quaternion(m: torch.Tensor) -> torch.Tensor:
    """Quaternions (..., 4) ``[w, x, y, z]`` with w >= 0 of rotation matrices (..., 3, 3)."""
    dtype, m = m.dtype, m.double()
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    candidates = torch.stack(
        [
            torch.stack([1 + trace, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
            torch.stack([m[..., 2, 1] - m[..., 1, 2], 1 + 2 * m[..., 0, 0] - trace, m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
            torch.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], 1 + 2 * m[..., 1, 1] - trace, m[..., 1, 2] + m[..., 2, 1]], -1),
            torch.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1], 1 + 2 * m[..., 2, 2] - trace], -1),
        ],
        dim=-2,
    )  # (..., 4, 4): row k is 4 q q_k, best conditioned where q_k is largest
    best = candidates.norm(dim=-1).argmax(dim=-1)
    q = torch.gather(candidates, -2, best[..., None, None].expand(*best.shape, 1, 4)).squeeze(-2)
    q = F.normalize(q, dim=-1)
    return torch.where(q[..., :1] < 0, -q, q).to(dtype)


def pose_to_params(pose: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(quaternions (..., 4), translations (..., 3)) of camera-to-world poses (..., 4, 4): the paper's 7-D pose
    vector."""
    return matrix_to_quaternion(pose[..., :3, :3]), pose[..., :3, 3].clone()


def params_to_pose(q: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
    """Camera-to-world poses (..., 4, 4) from quaternions (..., 4) and translations (..., 3)."""
    top = torch.cat([quaternion_to_matrix(q), t[..., None]], dim=-1)
    bottom = torch.tensor([0.0, 0.0, 0.0, 1.0], dtype=top.dtype, device=top.device).expand(*top.shape[:-2], 1, 4)
    return torch.cat([top, bottom], dim=-2)


def constant_velocity(previous: torch.Tensor, before: torch.Tensor) -> torch.Tensor:
    """The paper's initial pose T_i = T_{i-1} T_{i-2}^{-1} T_{i-1} (4, 4)."""
    return previous @ torch.linalg.inv(before) @ previous


def rotation_angle(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Angle in radians between the rotations of poses (..., 4, 4)."""
    relative = a[..., :3, :3].transpose(-1, -2) @ b[..., :3, :3]
    cos = (relative.diagonal(dim1=-2, dim2=-1).sum(-1) - 1) / 2
    return torch.arccos(cos.clamp(-1, 1))


def pose_gap(a: torch.Tensor, b: torch.Tensor) -> tuple[float, float]:
    """Translation (m) and rotation (degrees) between two poses (4, 4), in double precision."""
    a, b = a.double(), b.double()
    return float((b[:3, 3] - a[:3, 3]).norm()), math.degrees(float(rotation_angle(a, b)))


def pixel_rays(
    uv: torch.Tensor, camera: Camera, pose: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """World origins and directions (N, 3) of pixels ``uv`` (N, 2) (column, row) seen from ``pose``.

    Directions have unit camera-z, so a point at parameter z lies at depth z. ``pose`` may be (4, 4) or
    one pose per pixel (N, 4, 4).
    """
    return world_rays(camera_directions(uv, camera), pose)


def camera_directions(uv: torch.Tensor, camera: Camera) -> torch.Tensor:
    """Camera-frame directions (N, 3) with unit z of pixels ``uv`` (N, 2) (column, row)."""
    return torch.stack(
        [(uv[:, 0].float() - camera.cx) / camera.fx, (uv[:, 1].float() - camera.cy) / camera.fy, torch.ones(len(uv), device=uv.device)],
        dim=-1,
    )


def world_rays(local: torch.Tensor, pose: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """World origins and directions (N, 3) of camera-frame directions ``local`` (N, 3) from ``pose`` (4, 4) or
    one pose per direction (N, 4, 4)."""
    if pose.dim() == 2:
        return pose[:3, 3].expand_as(local), local @ pose[:3, :3].T
    return pose[:, :3, 3], (pose[:, :3, :3] @ local[..., None]).squeeze(-1)


def backproject(uv: torch.Tensor, depth: torch.Tensor, camera: Camera, pose: torch.Tensor) -> torch.Tensor:
    """World points (N, 3) of pixels ``uv`` (N, 2) with depths (N,)."""
    origins, directions = pixel_rays(uv, camera, pose)
    return origins + depth[:, None] * directions
