"""ScanNet scenes as the official SensReader exports them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.data.base import (
    DataError,
    FrameDataset,
    image_size,
    list_frames,
    read_matrix,
    require_dir,
)
from mute_slam.structures import Camera

SCANNET_DEPTH_SCALE = 1000.0
# scene0000_00's depth intrinsics: the peers' fixed default, used only when a scene has no intrinsic/ folder.
SCANNET_CAMERA = Camera(640, 480, 577.590698, 578.729797, 318.905426, 242.683609)


class ScanNetDataset(FrameDataset):
    """A ScanNet scene::

        <root>/[frames/]color/0.jpg ...          colour (1296x968), resized here to the depth size
        <root>/[frames/]depth/0.png ...          uint16 depth in millimetres (640x480)
        <root>/[frames/]pose/0.txt ...           4x4 camera-to-world; frames with inf/nan have no ground truth
        <root>/[frames/]intrinsic/intrinsic_depth.txt   4x4 K of the depth camera (used for every frame)

    Files are paired by their integer names. The ``frames/`` level (NICE-SLAM) is optional (ESLAM, Co-SLAM).

    Args:
        root: the scene folder.
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset` (the peers use crop_edge 10).
    """

    color_to_depth_size = True

    def __init__(self, root: str | Path, depth_scale: float = SCANNET_DEPTH_SCALE, stride: int = 1,
                 max_frames: int | None = None, resize: tuple[int, int] | None = None, crop_edge: int = 0) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = require_dir(Path(root), "ScanNet scene")
        base = self.root / "frames" if (self.root / "frames" / "color").is_dir() else self.root
        self.depth_scale = float(depth_scale)
        self.color_paths, self.depth_paths = list_frames(
            require_dir(base / "color", "ScanNet color"), require_dir(base / "depth", "ScanNet depth")
        )
        self.camera = self._camera(base, image_size(self.depth_paths[0]))
        self.poses = self._poses(base)

    def _camera(self, base: Path, size: tuple[int, int]) -> Camera:
        path = base / "intrinsic" / "intrinsic_depth.txt"
        if not path.is_file():
            return SCANNET_CAMERA.scaled(*size)
        k = read_matrix(path)
        return Camera(size[0], size[1], k[0, 0], k[1, 1], k[0, 2], k[1, 2])

    def _poses(self, base: Path) -> np.ndarray | None:
        folder = base / "pose"
        if not folder.is_dir():
            return None
        paths = {p.stem: p for p in folder.glob("*.txt")}
        poses = []
        for color in self.color_paths:
            if color.stem not in paths:
                raise DataError(f"pose file missing for frame {color.name}: {folder / (color.stem + '.txt')}")
            poses.append(read_matrix(paths[color.stem]))
        return np.stack(poses)
