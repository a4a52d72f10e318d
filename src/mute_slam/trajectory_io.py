"""Trajectories in the TUM RGB-D text format: ``timestamp tx ty tz qx qy qz qw`` per line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from mute_slam.atomic import atomic_write_text
from mute_slam.errors import DataError
from mute_slam.geometry import matrix_to_quaternion, params_to_pose


def write_tum(path: str | Path, timestamps, poses) -> None:
    """Write camera-to-world poses (N, 4, 4) with their timestamps (N,) atomically."""
    poses = torch.as_tensor(np.asarray(poses), dtype=torch.float64)
    q = matrix_to_quaternion(poses[:, :3, :3]).double()  # w, x, y, z
    lines = ["# timestamp tx ty tz qx qy qz qw"]
    for stamp, pose, (w, x, y, z) in zip(timestamps, poses, q.tolist()):
        tx, ty, tz = pose[:3, 3].tolist()
        lines.append(f"{float(stamp):.6f} {tx:.9f} {ty:.9f} {tz:.9f} {x:.9f} {y:.9f} {z:.9f} {w:.9f}")
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_tum(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(timestamps (N,), camera-to-world poses (N, 4, 4)) of a TUM-format file."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"trajectory file not found: {path}")
    rows = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        values = line.replace(",", " ").split()
        if len(values) != 8:
            raise DataError(f"{path}:{number}: expected 8 values (timestamp tx ty tz qx qy qz qw), got {len(values)}")
        try:
            rows.append([float(v) for v in values])
        except ValueError:
            raise DataError(f"{path}:{number}: not numeric: {line}") from None
    if not rows:
        raise DataError(f"{path}: no poses")
    data = np.asarray(rows)
    q = torch.tensor(data[:, [7, 4, 5, 6]])  # to w, x, y, z
    poses = params_to_pose(q.double(), torch.tensor(data[:, 1:4]).double()).numpy()
    return data[:, 0], poses
