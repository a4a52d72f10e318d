"""TUM RGB-D sequences in their original layout: colour and depth paired one to one as TUM's ``associate.py``
does, each pair with its nearest ground-truth pose as the peers do."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from mute_slam.data.base import (
    DataError,
    FrameDataset,
    image_size,
    require_dir,
    require_file,
    undistort_color,
)
from mute_slam.structures import Camera
from mute_slam.trajectory_io import read_tum

TUM_DEPTH_SCALE = 5000.0
# Calibrated colour cameras of the benchmark (TUM RGB-D documentation): intrinsics and k1 k2 p1 p2 k3.
TUM_SENSORS = {
    "fr1": (Camera(640, 480, 517.3, 516.5, 318.6, 255.3), (0.2624, -0.9531, -0.0054, 0.0026, 1.1633)),
    "fr2": (Camera(640, 480, 520.9, 521.0, 325.1, 249.7), (0.2312, -0.7849, -0.0033, -0.0001, 0.9172)),
    "fr3": (Camera(640, 480, 535.4, 539.2, 320.1, 247.6), None),  # fr3 images come undistorted
}


def read_list(path: Path) -> tuple[np.ndarray, list[str]]:
    """(timestamps, file names) of a TUM ``rgb.txt`` / ``depth.txt``."""
    stamps, names = [], []
    for number, line in enumerate(require_file(path, "TUM image list").read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        try:
            stamps.append(float(parts[0]))
            names.append(parts[1])
        except (IndexError, ValueError):
            raise DataError(f"{path}:{number}: expected 'timestamp filename', got {line!r}") from None
    if not stamps:
        raise DataError(f"no frames listed in {path}")
    return np.asarray(stamps), names


def nearest(reference: np.ndarray, queries: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index into sorted ``reference`` nearest each query, |time difference|)."""
    order = np.argsort(reference)
    ref = reference[order]
    right = np.clip(np.searchsorted(ref, queries), 1, len(ref) - 1) if len(ref) > 1 else np.zeros(len(queries), int)
    left = np.maximum(right - 1, 0)
    pick = np.where(np.abs(ref[left] - queries) <= np.abs(ref[right] - queries), left, right)
    return order[pick], np.abs(ref[pick] - queries)


def associate(first: np.ndarray, second: np.ndarray, max_difference: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices (i, j) pairing time stamps ``first[i]`` and ``second[j]`` one to one, as TUM's ``associate.py``:
    of all pairs closer than ``max_difference`` the closest are taken first, each stamp at most once; the
    pairs come back in ``first`` order."""
    order = np.argsort(second)
    ref = second[order]
    candidates = []
    for i, stamp in enumerate(first):
        low, high = np.searchsorted(ref, [stamp - max_difference, stamp + max_difference])
        candidates += [(abs(stamp - ref[k]), i, int(order[k])) for k in range(low, high)
                       if abs(stamp - ref[k]) < max_difference]
    used_first, used_second, pairs = set(), set(), []
    for _, i, j in sorted(candidates):
        if i not in used_first and j not in used_second:
            used_first.add(i)
            used_second.add(j)
            pairs.append((i, j))
    pairs.sort()
    return np.array([p[0] for p in pairs], dtype=int), np.array([p[1] for p in pairs], dtype=int)


def detect_sensor(root: Path) -> str | None:
    match = re.search(r"(?:freiburg|fr)_?([123])", str(root.resolve()).lower())
    return f"fr{match.group(1)}" if match else None


class TUMDataset(FrameDataset):
    """A TUM RGB-D sequence::

        <root>/rgb.txt, depth.txt     'timestamp filename' lists
        <root>/rgb/*.png              colour (undistorted here for fr1/fr2)
        <root>/depth/*.png            uint16 depth, metres = raw / 5000, registered to colour
        <root>/groundtruth.txt        optional 'timestamp tx ty tz qx qy qz qw' camera-to-world (mocap)

    Colour and depth images pair one to one within ``max_dt_depth`` seconds, closest pairs first (TUM's
    ``associate.py``; a colour frame whose depth image went to a closer colour frame is dropped, never given
    a depth image twice). Each pair takes the nearest ground-truth pose and is kept when it is within
    ``max_dt`` seconds (the peers' tolerance; mocap runs at 100 Hz). Frames keep their rgb time stamp. Poses
    stay in the mocap frame (ATE aligns anyway).

    Args:
        root: the sequence folder.
        sensor: ``fr1``, ``fr2``, ``fr3`` or ``auto`` (from the folder name, e.g. ``rgbd_dataset_freiburg1_xyz``).
        intrinsics: ``[fx, fy, cx, cy]`` overriding the sensor's (for images of any size).
        distortion: ``[k1, k2, p1, p2, k3]`` overriding the sensor's; ``[]`` for none.
        depth_scale: raw depth units per metre.
        max_dt: colour-to-pose association tolerance in seconds.
        max_dt_depth: colour-to-depth association tolerance in seconds (``associate.py``'s default).
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset` (the peers use resize [512, 384],
            crop_edge 8).
    """

    def __init__(self, root: str | Path, sensor: str = "auto", intrinsics: list[float] | None = None,
                 distortion: list[float] | None = None, depth_scale: float = TUM_DEPTH_SCALE,
                 max_dt: float = 0.08, max_dt_depth: float = 0.02, stride: int = 1, max_frames: int | None = None,
                 resize: tuple[int, int] | None = None, crop_edge: int = 0) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = require_dir(Path(root), "TUM sequence")
        self.depth_scale = float(depth_scale)
        rgb_t, rgb_names = read_list(self.root / "rgb.txt")
        depth_t, depth_names = read_list(self.root / "depth.txt")
        rgb_i, depth_i = associate(rgb_t, depth_t, max_dt_depth)
        self.poses: np.ndarray | None = None
        gt_path = self.root / "groundtruth.txt"
        if gt_path.is_file():
            gt_t, gt_poses = read_tum(gt_path)
            gt_i, gt_dt = nearest(gt_t, rgb_t[rgb_i])
            keep = gt_dt < max_dt
            rgb_i, depth_i, self.poses = rgb_i[keep], depth_i[keep], gt_poses[gt_i[keep]]
        if not len(rgb_i):
            raise DataError(f"{self.root}: no rgb frame has a depth image within {max_dt_depth} s (and a pose "
                            f"within {max_dt} s)")
        self.timestamps = rgb_t[rgb_i]
        self.color_paths = [self.root / rgb_names[i] for i in rgb_i]
        self.depth_paths = [self.root / depth_names[j] for j in depth_i]
        self.camera, self.distortion = self._calibration(sensor, intrinsics, distortion)

    def _calibration(self, sensor, intrinsics, distortion):
        name = detect_sensor(self.root) if sensor == "auto" else sensor
        if name is not None and name not in TUM_SENSORS:
            raise DataError(f"sensor must be one of auto, {', '.join(TUM_SENSORS)}; got {sensor!r}")
        if name is None and intrinsics is None:
            raise DataError(
                f"{self.root}: cannot tell the TUM camera (fr1/fr2/fr3) from the folder name; "
                "set sensor or intrinsics"
            )
        camera, dist = TUM_SENSORS[name] if name else (None, None)
        if intrinsics is not None:
            if len(intrinsics) != 4:
                raise DataError(f"intrinsics must be [fx, fy, cx, cy], got {intrinsics}")
            width, height = image_size(self.color_paths[0])
            camera = Camera(width, height, *map(float, intrinsics))
        if distortion is not None:
            if len(distortion) not in (0, 4, 5):
                raise DataError(f"distortion must be [k1, k2, p1, p2, k3] (or []), got {distortion}")
            dist = tuple(distortion) or None
        return camera, dist

    def prepare_color(self, rgb: np.ndarray) -> np.ndarray:
        return undistort_color(rgb, self.camera, self.distortion)
