"""Replica in the NICE-SLAM render layout (also what ``mute-slam synth`` writes)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

from mute_slam.data.base import (
    DataError,
    DataWarning,
    FrameDataset,
    list_frames,
    read_pose_lines,
    require_dir,
)
from mute_slam.structures import Camera

# The intrinsics of NICE-SLAM's Replica renders, used when no cam_params.json is found.
REPLICA_CAMERA = Camera(1200, 680, 600.0, 600.0, 599.5, 339.5)
REPLICA_DEPTH_SCALE = 6553.5


def read_cam_params(folder: Path) -> tuple[Camera, float, Path] | None:
    """Camera, depth scale and the file, from ``cam_params.json`` in ``folder`` or its parent, as the Replica
    release ships it: ``{"camera": {"w", "h", "fx", "fy", "cx", "cy", "scale"}}``."""
    for candidate in (folder / "cam_params.json", folder.parent / "cam_params.json"):
        if candidate.is_file():
            try:
                cam = json.loads(candidate.read_text())["camera"]
                camera = Camera(int(cam["w"]), int(cam["h"]), float(cam["fx"]), float(cam["fy"]),
                                float(cam["cx"]), float(cam["cy"]))
                return camera, float(cam["scale"]), candidate
            except (KeyError, TypeError, ValueError, json.JSONDecodeError) as error:
                raise DataError(f"{candidate}: not a Replica cam_params.json ({error})") from None
    return None


class ReplicaDataset(FrameDataset):
    """A Replica sequence in the NICE-SLAM layout::

        <root>/
          results/frame000000.jpg ...   colour
          results/depth000000.png ...   uint16 depth, metres = raw / scale (6553.5)
          traj.txt                      one row-major 4x4 camera-to-world per line (OpenCV axes)
          cam_params.json               optional here or in the parent folder

    Args:
        root: the sequence folder.
        camera: intrinsics when no cam_params.json is found (default: NICE-SLAM's Replica camera).
        depth_scale: raw depth units per metre; given, it wins over cam_params.json's ``scale`` (a warning
            names both when they differ); None = cam_params.json's, else 6553.5.
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset`.
    """

    def __init__(
        self,
        root: str | Path,
        camera: Camera | None = None,
        depth_scale: float | None = None,
        stride: int = 1,
        max_frames: int | None = None,
        resize: tuple[int, int] | None = None,
        crop_edge: int = 0,
    ) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = require_dir(Path(root), "Replica sequence")
        results = require_dir(self.root / "results", "Replica results")
        self.color_paths, self.depth_paths = list_frames(results, results, ("frame*.jpg", "frame*.png"), "depth*.png")
        found = read_cam_params(self.root)
        self.camera, self.depth_scale = found[:2] if found else (camera or REPLICA_CAMERA, REPLICA_DEPTH_SCALE)
        if found:
            self.depth_scale_source = f"scale in {found[2]}"
        if depth_scale is not None:
            if found and float(depth_scale) != self.depth_scale:
                warnings.warn(f"--data.depth_scale {depth_scale:g} overrides scale {self.depth_scale:g} of {found[2]}",
                              DataWarning, stacklevel=2)
            self.depth_scale, self.depth_scale_source = float(depth_scale), "--data.depth_scale"
        self.poses = read_pose_lines(self.root / "traj.txt", len(self.color_paths))

    @property
    def gt_mesh_path(self) -> Path | None:
        for candidate in (self.root / "mesh.ply", self.root.parent / f"{self.root.name}_mesh.ply"):
            if candidate.is_file():
                return candidate
        return None
