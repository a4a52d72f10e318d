"""Which voxels were observed: near a depth measurement of some keyframe, so meshing never invents walls
in space no camera has seen."""

from __future__ import annotations

import torch
import torch.nn.functional as F

from mute_slam.geometry import backproject


def keyframe_points(keyframes, trajectory) -> torch.Tensor:
    """(N, 3) world points of every stored keyframe pixel, placed with the keyframe's current (refined) pose."""
    points = [backproject(kf.uv.long(), kf.depth, kf.camera, trajectory.pose(kf.index)) for kf in keyframes]
    return torch.cat(points) if points else torch.zeros(0, 3)


def observed_volume(points: torch.Tensor, origin: torch.Tensor, voxel: float, shape: tuple[int, int, int],
                    radius: float) -> torch.Tensor:
    """(X, Y, Z) bool grid: True within ``radius`` (Chebyshev, in voxels rounded up) of any of ``points``.

    Grid node (i, j, k) sits at ``origin + voxel * (i, j, k)``.
    """
    grid = torch.zeros(shape, dtype=torch.float32)
    index = torch.round((points - origin) / voxel).long()
    inside = ((index >= 0) & (index < torch.tensor(shape))).all(1)
    index = index[inside]
    grid[index[:, 0], index[:, 1], index[:, 2]] = 1.0
    reach = max(1, int(-(-radius // voxel)))
    grown = F.max_pool3d(grid[None, None], kernel_size=2 * reach + 1, stride=1, padding=reach)[0, 0]
    return grown > 0
