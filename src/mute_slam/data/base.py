"""The base of every data-set reader: frames in order, with stride and length limits, one output type.

A reader implements :meth:`FrameDataset.read` for one raw index; the base turns images into the library's
conventions (colour float [0, 1] RGB, depth float metres with 0 invalid, pose camera-to-world OpenCV axes),
applies the optional resize and edge crop, and checks what it reads, so bad input fails with one line
naming the file.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from mute_slam.errors import DataError, DataWarning
from mute_slam.structures import Camera, Frame

# Raw units per metre of the common RGB-D formats, to name the likely one when a scale looks wrong.
KNOWN_DEPTH_SCALES = (1000.0, 5000.0, 6553.5, 1.0)
PLAUSIBLE_MEDIAN_DEPTH_M = (0.1, 20.0)  # outside: a warning naming the likely scale
POSSIBLE_MEDIAN_DEPTH_M = (0.01, 100.0)  # outside: no RGB-D sensor measures that, an error


def require_dir(path: Path, what: str) -> Path:
    path = Path(path)
    if not path.is_dir():
        raise DataError(f"{what} folder not found: {path}")
    return path


def require_file(path: Path, what: str) -> Path:
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{what} not found: {path}")
    return path


def numeric_sorted(paths) -> list[Path]:
    """Paths sorted by the first integer in their name (``10.png`` after ``9.png``)."""

    def key(path: Path):
        match = re.search(r"\d+", path.name)
        return (int(match.group()) if match else -1, path.name)

    return sorted(paths, key=key)


def read_color(path: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W, 3) uint8 RGB of an image file; ``size`` = (width, height) it must have, if given."""
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise DataError(f"cannot read colour image {path} (missing, corrupt or not an image)")
    if size is not None and (image.shape[1], image.shape[0]) != tuple(size):
        raise DataError(f"colour image {path} is {image.shape[1]}x{image.shape[0]}, expected {size[0]}x{size[1]}")
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def resize_color(rgb: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Colour resized (bilinear) to ``size`` = (width, height), e.g. ScanNet's 1296x968 to its depth's 640x480."""
    import cv2

    if (rgb.shape[1], rgb.shape[0]) == tuple(size):
        return rgb
    return cv2.resize(rgb, tuple(size), interpolation=cv2.INTER_LINEAR)


def undistort_color(rgb: np.ndarray, camera: Camera, distortion: tuple[float, ...] | None) -> np.ndarray:
    """Colour undistorted with OpenCV's ``k1 k2 p1 p2 [k3]`` model (none: unchanged). Colour only, as the peers
    do: registered depth is already resampled."""
    import cv2

    return rgb if distortion is None else cv2.undistort(rgb, camera.matrix(), np.asarray(distortion))


def read_depth(path: Path, scale: float, size: tuple[int, int] | None = None, invalid: tuple[int, ...] = ()) -> np.ndarray:
    """(H, W) float32 metres of a 16-bit depth PNG divided by ``scale`` (raw units per metre); raw values in
    ``invalid`` (besides 0) become 0."""
    import cv2

    raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise DataError(f"cannot read depth image {path} (missing, corrupt or not an image)")
    if raw.dtype != np.uint16 or raw.ndim != 2:
        raise DataError(f"depth image {path} must be single-channel 16-bit, got {raw.dtype} with shape {raw.shape}")
    if size is not None and (raw.shape[1], raw.shape[0]) != tuple(size):
        raise DataError(f"depth image {path} is {raw.shape[1]}x{raw.shape[0]}, expected {size[0]}x{size[1]}")
    depth = raw.astype(np.float32) / float(scale)
    for value in invalid:
        depth[raw == value] = 0.0
    return depth


def check_pose(pose: np.ndarray, where: str) -> np.ndarray:
    pose = np.asarray(pose, dtype=np.float64)
    if pose.shape != (4, 4):
        raise DataError(f"{where}: pose must be 4x4, got shape {pose.shape}")
    return pose


def read_matrix(path: Path, shape: tuple[int, int] = (4, 4)) -> np.ndarray:
    """A whitespace-separated numeric matrix file of the given shape (a ScanNet or 7-Scenes pose, a K)."""
    try:
        values = np.loadtxt(path, dtype=np.float64, ndmin=2)
    except (OSError, ValueError) as error:
        raise DataError(f"{path}: not a numeric matrix ({error})") from None
    if values.shape != shape:
        raise DataError(f"{path}: expected a {shape[0]}x{shape[1]} matrix, got shape {values.shape}")
    return values


def read_pose_lines(path: Path, frames: int) -> np.ndarray:
    """(frames, 4, 4) camera-to-world poses of a file with one row-major 4x4 per line (Replica ``traj.txt``)."""
    require_file(path, "trajectory file")
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    for number, row in enumerate(rows, 1):
        if len(row) != 16:
            raise DataError(f"{path}:{number}: expected 16 numbers (a row-major 4x4 pose), got {len(row)}")
    if len(rows) < frames:
        raise DataError(f"{path}: {len(rows)} poses for {frames} frames")
    try:
        return np.asarray(rows[:frames], dtype=np.float64).reshape(-1, 4, 4)
    except ValueError as error:
        raise DataError(f"{path}: not numeric ({error})") from None


def list_frames(color_dir: Path, depth_dir: Path, color_patterns: tuple[str, ...] = ("*.jpg", "*.png"),
                depth_pattern: str = "*.png") -> tuple[list[Path], list[Path]]:
    """Colour and depth files of a sequence in frame order (numeric), checked to pair up one to one."""
    colors: list[Path] = []
    for pattern in color_patterns:
        colors = numeric_sorted(color_dir.glob(pattern))
        if colors:
            break
    depths = numeric_sorted(depth_dir.glob(depth_pattern))
    if not colors:
        raise DataError(f"no colour frames ({' or '.join(color_patterns)}) in {color_dir}")
    if len(colors) != len(depths):
        where = color_dir if color_dir == depth_dir else f"{color_dir} and {depth_dir}"
        raise DataError(f"{where}: {len(colors)} colour frames but {len(depths)} depth frames")
    return colors, depths


def image_size(path: Path) -> tuple[int, int]:
    """(width, height) of an image file, read once to learn a sequence's resolution."""
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise DataError(f"cannot read image {path} (missing, corrupt or not an image)")
    return image.shape[1], image.shape[0]


def likely_depth_scale(median_raw: float) -> float:
    """The known depth scale that puts a raw median value closest to a room-sized 2 m."""
    return min(KNOWN_DEPTH_SCALES, key=lambda s: abs(np.log(median_raw / s / 2.0)))


class FrameDataset(Dataset):
    """Frames of one RGB-D sequence, in order.

    Readers set ``root`` (for messages) and ``depth_scale`` (raw units per metre), and where the scale came
    from (``depth_scale_source``: the option, or the file that set it).

    Args:
        stride: keep every ``stride``-th frame.
        max_frames: stop after this many frames (after stride); None = all.
        resize: ``[width, height]`` to resize every frame to (colour bilinear, depth nearest), as the peers'
            TUM ``crop_size``; None = keep the size.
        crop_edge: pixels cut from every border after resizing (peers: ScanNet 10, TUM 8).
    """

    root: Path
    depth_scale: float
    depth_scale_source = "--data.depth_scale"

    def __init__(self, stride: int = 1, max_frames: int | None = None,
                 resize: tuple[int, int] | None = None, crop_edge: int = 0) -> None:
        if stride < 1:
            raise DataError(f"stride must be >= 1, got {stride}")
        if max_frames is not None and max_frames < 1:
            raise DataError(f"max_frames must be >= 1, got {max_frames}")
        if resize is not None and (len(resize) != 2 or min(resize) < 1):
            raise DataError(f"resize must be [width, height] with positive sizes, got {resize}")
        if crop_edge < 0:
            raise DataError(f"crop_edge must be >= 0, got {crop_edge}")
        self.stride, self.max_frames = stride, max_frames
        self.resize = None if resize is None else (int(resize[0]), int(resize[1]))
        self.crop_edge = int(crop_edge)
        self._scale_checked = False

    # What a reader provides: lists of colour and depth files, the camera, and poses / time stamps (or None);
    # read() below serves them. Readers whose files are not one per frame override raw_length() and read().
    color_paths: list[Path]
    depth_paths: list[Path]
    camera: Camera
    poses: np.ndarray | None = None
    timestamps: np.ndarray | None = None
    color_to_depth_size = False  # resize colour to the camera (depth) size instead of requiring that size
    invalid_depth: tuple[int, ...] = ()  # raw depth values that mean "no measurement", besides 0

    def raw_length(self) -> int:
        """Number of frames on disk."""
        return len(self.depth_paths)

    def prepare_color(self, rgb: np.ndarray) -> np.ndarray:
        """Per-data-set colour correction (TUM: undistortion); none by default."""
        return rgb

    def read(self, raw_index: int) -> tuple[np.ndarray, np.ndarray, Camera, np.ndarray | None, float | None]:
        """(rgb uint8 (H, W, 3), depth metres (H, W), camera, pose (4, 4) or None, timestamp or None)."""
        size = (self.camera.width, self.camera.height)
        path = self.color_paths[raw_index]
        rgb = resize_color(read_color(path), size) if self.color_to_depth_size else read_color(path, size)
        depth = read_depth(self.depth_paths[raw_index], self.depth_scale, size, self.invalid_depth)
        pose = None if self.poses is None else self.poses[raw_index]
        stamp = None if self.timestamps is None else float(self.timestamps[raw_index])
        return self.prepare_color(rgb), depth, self.camera, pose, stamp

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
        rgb, depth, camera = self._adjust(rgb, depth, camera)
        source = self.source(index * self.stride)
        if not self._scale_checked:
            self._check_depth_scale(depth, source)
        if index == 0 and self.poses is not None:
            self._check_poses()
        pose_t = None
        if pose is not None and np.isfinite(pose).all():
            pose_t = torch.from_numpy(np.asarray(pose, dtype=np.float32))
        return Frame(
            index=index,
            rgb=torch.from_numpy(np.ascontiguousarray(rgb, dtype=np.float32) / 255.0),
            depth=torch.from_numpy(np.ascontiguousarray(depth, dtype=np.float32)),
            camera=camera,
            pose=pose_t,
            timestamp=float(index) if stamp is None else float(stamp),
            source=source,
        )

    def seconds(self, index: int, fps: float) -> float:
        """Recorded time of frame ``index``: the data set's time stamp, else ``index / fps``."""
        return float(self.timestamps[index * self.stride]) if self.timestamps is not None else index / fps

    def source(self, raw_index: int) -> str:
        """The file a frame's messages name: its depth image."""
        return str(self.depth_paths[raw_index]) if raw_index < len(getattr(self, "depth_paths", ())) else ""

    def _adjust(self, rgb: np.ndarray, depth: np.ndarray, camera: Camera):
        import cv2

        if self.resize is not None and self.resize != (camera.width, camera.height):
            rgb = cv2.resize(rgb, self.resize, interpolation=cv2.INTER_LINEAR)
            depth = cv2.resize(depth, self.resize, interpolation=cv2.INTER_NEAREST)
            camera = camera.scaled(*self.resize)
        if self.crop_edge:
            e = self.crop_edge
            try:
                camera = camera.cropped(e)
            except ValueError as error:
                raise DataError(f"crop_edge: {error}") from None
            rgb, depth = rgb[e:-e, e:-e], depth[e:-e, e:-e]
        return rgb, depth, camera

    def _check_poses(self) -> None:
        used = np.asarray(self.poses)[: self.raw_length() : self.stride][: len(self)]
        finite = np.isfinite(used).all(axis=(1, 2))
        if not finite.all():
            warnings.warn(f"{self.root}: {int((~finite).sum())} of {len(finite)} ground-truth poses are not finite "
                          "(NaN or inf); those frames are tracked but left out of ATE", DataWarning, stacklevel=3)

    def _check_depth_scale(self, depth: np.ndarray, source: str) -> None:
        """Depth in the first frame with depth: a median beyond any RGB-D sensor's range is an error (the scale
        is wrong, and the sub-maps would be sized in kilometres), an unusual one a warning; both name the
        likely scale."""
        valid = depth[depth > 0]
        if valid.size == 0:
            return  # the SLAM loop says what to do about a frame without depth
        self._scale_checked = True
        median = float(np.median(valid))
        likely = likely_depth_scale(median * self.depth_scale)
        what = (f"{source or self.root}: median depth is {median:.3g} m with depth scale {self.depth_scale:g} "
                f"({self.depth_scale_source})")
        low, high = POSSIBLE_MEDIAN_DEPTH_M
        if not low <= median <= high:
            raise DataError(f"{what}, which no RGB-D sensor measures; the likely depth scale is {likely:g} "
                            "raw units per metre")
        low, high = PLAUSIBLE_MEDIAN_DEPTH_M
        if not low <= median <= high:
            warnings.warn(f"{what}, outside {low:g}-{high:g} m; the likely depth scale is {likely:g}",
                          DataWarning, stacklevel=3)
