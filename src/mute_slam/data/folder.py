"""A plain folder layout for a user's own RGB-D sensor."""

from __future__ import annotations

import json
from pathlib import Path

from mute_slam.data.base import (
    DataError,
    FrameDataset,
    list_frames,
    read_pose_lines,
    require_dir,
    require_file,
)
from mute_slam.structures import Camera


def read_intrinsics_json(path: Path) -> tuple[Camera, float]:
    """(camera, depth scale) of an ``intrinsics.json``: width, height, fx, fy, cx, cy, depth_scale."""
    try:
        data = json.loads(path.read_text())
        camera = Camera(int(data["width"]), int(data["height"]), float(data["fx"]), float(data["fy"]),
                        float(data["cx"]), float(data["cy"]))
        return camera, float(data.get("depth_scale", 1000.0))
    except KeyError as error:
        raise DataError(f"{path}: missing key {error} (needs width, height, fx, fy, cx, cy)") from None
    except (TypeError, ValueError, json.JSONDecodeError) as error:
        raise DataError(f"{path}: not a valid intrinsics file ({error})") from None


class FolderDataset(FrameDataset):
    """Your own sensor's frames::

        <root>/color/000000.png ...    colour (.png or .jpg); resized to the depth size if it differs
        <root>/depth/000000.png ...    uint16 depth registered to colour; metres = raw / depth_scale
        <root>/intrinsics.json         {"width": 640, "height": 480, "fx": ..., "fy": ..., "cx": ..., "cy": ...,
                                        "depth_scale": 1000}  (of the depth image; depth_scale optional)
        <root>/poses.txt               optional: one row-major 4x4 camera-to-world per frame (OpenCV axes:
                                        x right, y down, z forward), used for evaluation only

    Frames pair up by sorted (numeric) names. Without ``poses.txt`` the run starts at the identity.

    Args:
        root: the folder.
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset`.
    """

    color_to_depth_size = True

    def __init__(self, root: str | Path, stride: int = 1, max_frames: int | None = None,
                 resize: tuple[int, int] | None = None, crop_edge: int = 0) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = require_dir(Path(root), "frame")
        intrinsics = require_file(self.root / "intrinsics.json", "intrinsics file")
        self.camera, self.depth_scale = read_intrinsics_json(intrinsics)
        self.depth_scale_source = f"depth_scale in {intrinsics}"
        self.color_paths, self.depth_paths = list_frames(
            require_dir(self.root / "color", "color"), require_dir(self.root / "depth", "depth")
        )
        poses = self.root / "poses.txt"
        self.poses = read_pose_lines(poses, len(self.color_paths)) if poses.is_file() else None
