"""The space the keyframes observed, as coarse voxels: tracking draws its rays from the pixels that look into it.

Why: a frame's leading edge, the part of its view no keyframe has seen yet, is space the map has not learned (its
sub-map's untrained features, or a surface only guessed at from a grazing view). Rays there pull the pose toward
what the map holds, the view of the last keyframes, so the tracked camera lags its motion and each keyframe maps
new surface from a pose that lags a little more: on the room with exact depth the error without alignment grew to
1.3-2 cm in the direction of motion over 60 frames. Measured: ``suites/observed_rays.yaml``.
"""

from __future__ import annotations

import torch

from mute_slam.errors import DataError
from mute_slam.geometry import backproject
from mute_slam.mesh.observed import keyframe_points
from mute_slam.structures import Camera

_BITS = 21  # per axis in a voxel's key: 2^21 voxels, 100 km at 5 cm
_OFFSET = 1 << (_BITS - 1)


def voxel_keys(points: torch.Tensor, voxel: float) -> torch.Tensor:
    """(N,) int64 key of the ``voxel``-metre cell holding each of ``points`` (N, 3)."""
    index = (torch.floor(points / voxel).long() + _OFFSET).clamp(0, (1 << _BITS) - 1)
    return (index[:, 0] << (2 * _BITS)) | (index[:, 1] << _BITS) | index[:, 2]


class ObservedSpace:
    """Cells of ``voxel`` metres that hold a stored depth point of some keyframe, each placed with its keyframe's
    pose when :meth:`update` first saw it (a pose's later refinement moves it millimetres, well inside a cell).

    Reads the keyframes and their poses; tracking reads :meth:`select`. Checkpointed, so a resumed run draws the
    rays an uninterrupted one does; after a loop closure (which moves keyframes) it is rebuilt from the keyframes'
    new poses. Only the tracking thread writes it (under concurrency too: loops close on that thread).

    Args:
        voxel: cell size in metres (> 0).
        min_share: when fewer of a frame's pixels than this fraction look into observed space (a view mostly
            of new space, or a pose far off), every pixel stays a candidate.
    """

    def __init__(self, voxel: float, min_share: float = 0.3) -> None:
        if voxel <= 0:
            raise DataError(f"tracking.observed_voxel must be > 0 to select rays (0 switches it off), got {voxel}")
        self.voxel, self.min_share = voxel, min_share
        self.keys = torch.zeros(0, dtype=torch.long)  # sorted, unique
        self.seen: set[int] = set()  # keyframe indices whose points are in

    def state_dict(self) -> dict:
        return {"keys": self.keys, "seen": sorted(self.seen)}

    def load_state_dict(self, state: dict) -> None:
        """``state`` from :meth:`state_dict`; empty (a checkpoint from before this option): rebuilt from the
        keyframes at their current poses on the next :meth:`update`."""
        self.keys, self.seen = state.get("keys", torch.zeros(0, dtype=torch.long)), set(state.get("seen", []))

    def reset(self) -> None:
        """Forget every cell: the next :meth:`update` places all keyframes again at their current poses."""
        self.keys, self.seen = torch.zeros(0, dtype=torch.long), set()

    def update(self, keyframes, trajectory) -> None:
        """Add the cells of the keyframes not yet in."""
        new = [keyframe for keyframe in keyframes if keyframe.index not in self.seen]
        if not new:
            return
        keys = voxel_keys(keyframe_points(new, trajectory), self.voxel)
        self.keys = torch.unique(torch.cat([self.keys, keys]))
        self.seen.update(keyframe.index for keyframe in new)

    def contains(self, points: torch.Tensor) -> torch.Tensor:
        """(N,) bool: the point lies in an observed cell."""
        keys = self.keys
        if not keys.numel():
            return torch.zeros(points.shape[0], dtype=torch.bool)
        query = voxel_keys(points, self.voxel)
        at = torch.searchsorted(keys, query).clamp(max=keys.numel() - 1)
        return keys[at] == query

    def select(self, pixels: torch.Tensor, depth: torch.Tensor, camera: Camera, pose: torch.Tensor) -> torch.Tensor:
        """Those of ``pixels`` (N, 2) (column, row) whose measured surface point, seen from ``pose``, lies in
        observed space; all of them when fewer than ``min_share`` do."""
        z = depth[pixels[:, 1], pixels[:, 0]]
        inside = self.contains(backproject(pixels.float(), z, camera, pose))
        return pixels[inside] if float(inside.float().mean()) >= self.min_share else pixels
