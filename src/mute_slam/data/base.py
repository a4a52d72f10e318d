"""The base of every data-set reader: frames in order, with stride and length limits, one output type.

A reader implements :meth:`FrameDataset.read` for one raw index; the base turns images into the library's
conventions (colour float [0, 1] RGB, depth float metres with 0 invalid, pose camera-to-world OpenCV axes)
and checks what it reads, so bad input fails with one line naming the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from mute_slam.structures import Camera, Frame


class DataError(ValueError):
    """Bad input data: the message names the file or option and what is wrong."""


def require_dir(path: Path, what: str) -> Path:
    path = Path(path)
    if not path.is_dir():
        raise DataError(f"{what} folder not found: {path}")
    return path


def read_color(path: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W, 3) uint8 RGB of an image file; ``size`` = (width, height) it must have, if given."""
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise DataError(f"cannot read colour image {path} (missing, corrupt or not an image)")
    if size is not None and (image.shape[1], image.shape[0]) != tuple(size):
        raise DataError(f"colour image {path} is {image.shape[1]}x{image.shape[0]}, expected {size[0]}x{size[1]}")
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def read_depth(path: Path, scale: float, size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W) float32 metres of a 16-bit depth PNG divided by ``scale`` (raw units per metre)."""
    import cv2

    raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise DataError(f"cannot read depth image {path} (missing, corrupt or not an image)")
    if raw.dtype != np.uint16 or raw.ndim != 2:
        raise DataError(f"depth image {path} must be single-channel 16-bit, got {raw.dtype} with shape {raw.shape}")
    if size is not None and (raw.shape[1], raw.shape[0]) != tuple(size):
        raise DataError(f"depth image {path} is {raw.shape[1]}x{raw.shape[0]}, expected {size[0]}x{size[1]}")
    return raw.astype(np.float32) / float(scale)


def check_pose(pose: np.ndarray, where: str) -> np.ndarray:
    pose = np.asarray(pose, dtype=np.float64)
    if pose.shape != (4, 4):
        raise DataError(f"{where}: pose must be 4x4, got shape {pose.shape}")
    return pose


class FrameDataset(Dataset):
    """Frames of one RGB-D sequence, in order.

    Args:
        stride: keep every ``stride``-th frame.
        max_frames: stop after this many frames (after stride); None = all.
    """

    def __init__(self, stride: int = 1, max_frames: int | None = None) -> None:
        if stride < 1:
            raise DataError(f"stride must be >= 1, got {stride}")
        if max_frames is not None and max_frames < 1:
            raise DataError(f"max_frames must be >= 1, got {max_frames}")
        self.stride, self.max_frames = stride, max_frames

    # What a reader provides.
    def raw_length(self) -> int:
        """Number of frames on disk."""
        raise NotImplementedError

    def read(self, raw_index: int) -> tuple[np.ndarray, np.ndarray, Camera, np.ndarray | None, float | None]:
        """(rgb uint8 (H, W, 3), depth metres (H, W), camera, pose (4, 4) or None, timestamp or None)."""
        raise NotImplementedError

    @property
    def gt_mesh_path(self) -> Path | None:
        """Ground-truth mesh of the scene, where the data set has one."""
        return None

    def __len__(self) -> int:
        n = (self.raw_length() + self.stride - 1) // self.stride
        return n if self.max_frames is None else min(n, self.max_frames)

    def __getitem__(self, index: int) -> Frame:
        if not 0 <= index < len(self):
            raise IndexError(f"frame {index} out of range (sequence has {len(self)})")
        rgb, depth, camera, pose, stamp = self.read(index * self.stride)
        pose_t = None
        if pose is not None and np.isfinite(pose).all():
            pose_t = torch.from_numpy(np.asarray(pose, dtype=np.float32))
        return Frame(
            index=index,
            rgb=torch.from_numpy(rgb.astype(np.float32) / 255.0),
            depth=torch.from_numpy(np.ascontiguousarray(depth, dtype=np.float32)),
            camera=camera,
            pose=pose_t,
            timestamp=float(index) if stamp is None else float(stamp),
        )
