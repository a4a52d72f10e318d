"""Microsoft 7-Scenes sequences (``seq-XX`` folders)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.data.base import (
    DataError,
    FrameDataset,
    image_size,
    numeric_sorted,
    read_matrix,
    require_dir,
)
from mute_slam.structures import Camera

# The data set's published defaults (Kinect v1 at 640x480).
SEVEN_SCENES_CAMERA = Camera(640, 480, 585.0, 585.0, 320.0, 240.0)
SEVEN_SCENES_DEPTH_SCALE = 1000.0
SEVEN_SCENES_INVALID_DEPTH = 65535


def read_intrinsics_file(path: Path, width: int, height: int) -> Camera:
    """A ``camera-intrinsics.txt``: a 3x3 K, or one line ``fx fy cx cy``."""
    try:
        values = np.loadtxt(path, dtype=np.float64, ndmin=2)
    except ValueError as error:
        raise DataError(f"{path}: not numeric ({error})") from None
    if values.shape == (3, 3):
        return Camera(width, height, values[0, 0], values[1, 1], values[0, 2], values[1, 2])
    if values.size == 4:
        return Camera(width, height, *values.ravel().tolist())
    raise DataError(f"{path}: expected a 3x3 intrinsic matrix or 'fx fy cx cy', got shape {values.shape}")


class SevenScenesDataset(FrameDataset):
    """One 7-Scenes sequence::

        <root>/frame-000000.color.png (or .jpg)
        <root>/frame-000000.depth.png   uint16 millimetres; 0 and 65535 are invalid
        <root>/frame-000000.pose.txt    4x4 camera-to-world
        <root>/camera-intrinsics.txt    optional (here or in the parent folder): 3x3 K or 'fx fy cx cy'

    Args:
        root: the ``seq-XX`` folder.
        depth_scale: raw depth units per metre.
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset`.
    """

    invalid_depth = (SEVEN_SCENES_INVALID_DEPTH,)

    def __init__(self, root: str | Path, depth_scale: float = SEVEN_SCENES_DEPTH_SCALE, stride: int = 1,
                 max_frames: int | None = None, resize: tuple[int, int] | None = None, crop_edge: int = 0) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = require_dir(Path(root), "7-Scenes sequence")
        self.depth_scale = float(depth_scale)
        self.depth_paths = numeric_sorted(self.root.glob("frame-*.depth.png"))
        if not self.depth_paths:
            raise DataError(f"no depth frames (frame-XXXXXX.depth.png) in {self.root}")
        self.color_paths, pose_paths = [], []
        for depth in self.depth_paths:
            stem = depth.name[: -len(".depth.png")]
            color = next((c for c in (depth.with_name(f"{stem}.color.png"), depth.with_name(f"{stem}.color.jpg"))
                          if c.is_file()), None)
            if color is None:
                raise DataError(f"colour frame missing for {depth.name}: {depth.with_name(stem + '.color.png')}")
            self.color_paths.append(color)
            pose_paths.append(depth.with_name(f"{stem}.pose.txt"))
        present = [p.is_file() for p in pose_paths]
        if any(present) and not all(present):
            raise DataError(f"pose file missing: {pose_paths[present.index(False)]}")
        self.poses = np.stack([read_matrix(p) for p in pose_paths]) if all(present) else None
        size = image_size(self.depth_paths[0])
        self.camera = SEVEN_SCENES_CAMERA.scaled(*size)
        for candidate in (self.root / "camera-intrinsics.txt", self.root.parent / "camera-intrinsics.txt"):
            if candidate.is_file():
                self.camera = read_intrinsics_file(candidate, *size)
                break
