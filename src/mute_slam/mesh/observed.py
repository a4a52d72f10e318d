"""Which voxels were observed: near a depth measurement of some keyframe, so meshing never invents walls
in space no camera has seen."""

from __future__ import annotations

import torch

from mute_slam.geometry import backproject


def keyframe_points(keyframes, trajectory) -> torch.Tensor:
    """(N, 3) world points of every stored keyframe pixel, placed with the keyframe's current (refined) pose."""
    points = [backproject(kf.uv.long(), kf.depth, kf.camera, trajectory.pose(kf.index)) for kf in keyframes]
    return torch.cat(points) if points else torch.zeros(0, 3)


def viewers(points: torch.Tensor, seen: torch.Tensor, keyframes, trajectory, count: int = 8) -> torch.Tensor:
    """(N, count, 3) for each of ``points``, the camera centres of the keyframes whose stored depth points
    (``seen``, as :func:`keyframe_points` gives them) lie nearest (``count`` of them): cameras that saw that
    part of the surface."""
    from scipy.spatial import cKDTree

    from mute_slam.runtime import ieee_denormals

    centres = torch.stack([trajectory.pose(kf.index)[:3, 3] for kf in keyframes])
    owner = torch.cat([torch.full((len(kf.depth),), k) for k, kf in enumerate(keyframes)])
    with ieee_denormals():  # cKDTree crashes under flush-to-zero
        nearest = cKDTree(seen.numpy()).query(points.numpy(), k=min(count, len(seen)), workers=-1)[1]
    return centres[owner[torch.from_numpy(nearest.reshape(len(points), -1))]]


def in_some_frustum(points: torch.Tensor, keyframes, trajectory, chunk: int = 262144) -> torch.Tensor:
    """(N,) bool: the point projects inside the image of at least one keyframe (in front of its camera)."""
    seen = torch.zeros(len(points), dtype=torch.bool)
    for kf in keyframes:
        c, pose = kf.camera, trajectory.pose(kf.index).to(points)
        rotation, centre = pose[:3, :3], pose[:3, 3]
        for start in range(0, len(points), chunk):
            u, v, z = c.project((points[start : start + chunk] - centre) @ rotation)
            inside = (z > 0) & (u >= -0.5) & (u <= c.width - 0.5) & (v >= -0.5) & (v <= c.height - 0.5)
            seen[start : start + chunk] |= inside
    return seen


def observed_nodes(points: torch.Tensor, origin: torch.Tensor, voxel: float, shape: tuple[int, int, int],
                   radius: float) -> torch.Tensor:
    """Sorted linear indices (row-major in ``shape``) of the grid nodes within ``radius`` (Chebyshev, in voxels
    rounded up, at least 2) of any of ``points`` (2 voxels keep whole marching cubes around a surface).

    Grid node (i, j, k) sits at ``origin + voxel * (i, j, k)``. The cube is grown one axis at a time over the
    occupied voxels only: the cost follows the surface's voxels, not the volume's (a max-pool over a whole
    single-map box took 23 s), and no grid of the whole volume is made (at 1 cm a room's is 300 M nodes).
    """
    size = torch.tensor(shape)
    index = torch.round((points - origin) / voxel).long()
    index = index[((index >= 0) & (index < size)).all(1)]
    strides = (shape[1] * shape[2], shape[2], 1)
    linear = torch.unique(index @ torch.tensor(strides))
    reach = max(2, int(-(-radius // voxel)))
    offsets = torch.arange(-reach, reach + 1)
    for axis, stride in enumerate(strides):
        coordinate = (linear // stride) % shape[axis]
        moved = coordinate[:, None] + offsets
        keep = (moved >= 0) & (moved < shape[axis])
        linear = torch.unique((linear[:, None] + offsets * stride)[keep])
    return linear


def observed_volume(points: torch.Tensor, origin: torch.Tensor, voxel: float, shape: tuple[int, int, int],
                    radius: float) -> torch.Tensor:
    """(X, Y, Z) bool grid of :func:`observed_nodes`."""
    grid = torch.zeros(shape, dtype=torch.bool)
    grid.view(-1)[observed_nodes(points, origin, voxel, shape, radius)] = True
    return grid
