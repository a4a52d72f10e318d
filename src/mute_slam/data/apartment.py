"""NICE-SLAM's self-captured Apartment (Azure Kinect) layout, with an Open3D ``.log`` trajectory."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.data.base import (
    DataError,
    FrameDataset,
    image_size,
    list_frames,
    require_dir,
)
from mute_slam.structures import Camera

APARTMENT_CAMERA = Camera(1280, 720, 607.469, 607.453, 636.997, 369.269)
APARTMENT_DEPTH_SCALE = 1000.0


def read_open3d_log(path: Path) -> np.ndarray:
    """(N, 4, 4) camera-to-world poses of an Open3D ``.log`` file: per pose a 'id id fitness' line, then 4 rows."""
    lines = [line.split() for line in path.read_text().splitlines() if line.strip()]
    if len(lines) % 5:
        raise DataError(f"{path}: {len(lines)} lines is not a whole number of 5-line pose blocks")
    poses = []
    for block in range(0, len(lines), 5):
        rows = lines[block + 1 : block + 5]
        if any(len(row) != 4 for row in rows):
            raise DataError(f"{path}:{block + 2}: expected 4 rows of 4 numbers after the header line")
        try:
            poses.append(np.asarray(rows, dtype=np.float64))
        except ValueError as error:
            raise DataError(f"{path}:{block + 2}: not numeric ({error})") from None
    return np.stack(poses)


class ApartmentDataset(FrameDataset):
    """The Apartment sequence (or any Azure Kinect capture in the same layout)::

        <root>/color/*.jpg              colour, zero-padded names
        <root>/depth/*.png              uint16 depth in millimetres
        <root>/scene/trajectory.log     optional Open3D .log camera-to-world (its "GT" is a Redwood
                                        reconstruction, not motion capture)

    Args:
        root: the sequence folder.
        intrinsics: ``[fx, fy, cx, cy]`` of another Azure Kinect capture (default: NICE-SLAM's Apartment
            calibration at 1280x720).
        depth_scale: raw depth units per metre.
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset`.
    """

    def __init__(self, root: str | Path, intrinsics: list[float] | None = None,
                 depth_scale: float = APARTMENT_DEPTH_SCALE,
                 stride: int = 1, max_frames: int | None = None, resize: tuple[int, int] | None = None,
                 crop_edge: int = 0) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = require_dir(Path(root), "Apartment sequence")
        self.depth_scale = float(depth_scale)
        self.color_paths, self.depth_paths = list_frames(
            require_dir(self.root / "color", "Apartment color"), require_dir(self.root / "depth", "Apartment depth")
        )
        self.camera = APARTMENT_CAMERA
        if intrinsics is not None:
            if len(intrinsics) != 4:
                raise DataError(f"intrinsics must be [fx, fy, cx, cy], got {intrinsics}")
            self.camera = Camera(*image_size(self.depth_paths[0]), *map(float, intrinsics))
        self.poses = None
        log = self.root / "scene" / "trajectory.log"
        if log.is_file():
            self.poses = read_open3d_log(log)
            if len(self.poses) < len(self.color_paths):
                raise DataError(f"{log}: {len(self.poses)} poses for {len(self.color_paths)} frames")
