"""Decoding the ROS messages an RGB-D bag holds: header stamps, images, camera info, poses and ``/tf`` chains.

ROS 1 and ROS 2 messages deserialised by ``rosbags`` differ only in some field names (``K`` / ``k``); the
functions here accept both.
"""

from __future__ import annotations

import struct

import numpy as np
import torch

from mute_slam.errors import DataError
from mute_slam.geometry import params_to_pose

COLOR_ENCODINGS = {"rgb8": (3, None), "bgr8": (3, "BGR"), "rgba8": (4, None), "bgra8": (4, "BGR"), "mono8": (1, None)}


def header_stamp(raw: bytes | memoryview, ros2: bool) -> float:
    """Seconds of the ``std_msgs/Header`` stamp every stamped message starts with, read from the raw bytes
    without decoding the payload: ROS 1 puts it after the ``seq`` word, CDR after its 4-byte encapsulation
    header; both at byte 4 (CDR's second byte says little- or big-endian)."""
    order = "<" if not ros2 or raw[1] == 1 else ">"
    sec, nsec = struct.unpack_from(f"{order}iI" if ros2 else "<II", raw, 4)
    return sec + nsec * 1e-9


def decode_color(msg, topic: str) -> np.ndarray:
    """(H, W, 3) uint8 RGB of a ``sensor_msgs/Image`` (rgb8, bgr8, rgba8, bgra8, mono8) or a
    ``sensor_msgs/CompressedImage`` (JPEG, PNG)."""
    import cv2

    if hasattr(msg, "format"):  # CompressedImage
        image = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR)
        if image is None:
            raise DataError(f"{topic}: cannot decode a compressed colour image (format {msg.format!r})")
        return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    if msg.encoding not in COLOR_ENCODINGS:
        raise DataError(f"{topic}: colour encoding {msg.encoding!r} is not supported "
                        f"(use one of {', '.join(COLOR_ENCODINGS)})")
    channels, order = COLOR_ENCODINGS[msg.encoding]
    image = _rows(msg, np.uint8, channels)
    if channels == 1:
        return np.repeat(image[..., None], 3, axis=2)
    image = image[..., :3]
    return np.ascontiguousarray(image[..., ::-1] if order == "BGR" else image)


def decode_depth(msg, topic: str, scale: float) -> np.ndarray:
    """(H, W) float32 metres of a depth image: ``16UC1`` / ``mono16`` raw units divided by ``scale``, ``32FC1``
    metres (NaN = no measurement); compressed: PNG (16-bit) or ROS's ``compressedDepth`` PNG."""
    import cv2

    if hasattr(msg, "format"):
        data = np.frombuffer(msg.data, np.uint8)
        if "compressedDepth" in msg.format:
            data = data[12:]  # its 12-byte header (format and quantisation), then a 16-bit PNG
        raw = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
        if raw is None or raw.dtype != np.uint16:
            raise DataError(f"{topic}: cannot decode a compressed depth image as 16-bit (format {msg.format!r})")
        return raw.astype(np.float32) / scale
    if msg.encoding in ("16UC1", "mono16"):
        return _rows(msg, np.uint16, 1).astype(np.float32) / scale
    if msg.encoding == "32FC1":
        depth = _rows(msg, np.float32, 1).copy()
        depth[~np.isfinite(depth) | (depth < 0)] = 0.0
        return depth
    raise DataError(f"{topic}: depth encoding {msg.encoding!r} is not supported (use 16UC1, mono16 or 32FC1)")


def _rows(msg, dtype, channels: int) -> np.ndarray:
    """The pixel rows of an Image, honouring its ``step`` (row padding) and byte order."""
    dtype = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    row_bytes = msg.width * channels * dtype.itemsize
    data = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)[:, :row_bytes]
    image = np.ascontiguousarray(data).view(dtype).reshape(msg.height, msg.width, channels)
    return (image[..., 0] if channels == 1 else image).astype(dtype.newbyteorder("="))


def camera_info(msg) -> tuple[int, int, list[float], list[float]]:
    """(width, height, [fx, fy, cx, cy], distortion) of a ``sensor_msgs/CameraInfo``."""
    k = np.asarray(msg.k if hasattr(msg, "k") else msg.K, dtype=float)
    d = np.asarray(msg.d if hasattr(msg, "d") else msg.D, dtype=float)
    return int(msg.width), int(msg.height), [k[0], k[4], k[2], k[5]], d.tolist()


def pose_of(translation, rotation) -> np.ndarray:
    """4x4 of a ``geometry_msgs`` translation (x, y, z) and quaternion (x, y, z, w)."""
    q = torch.tensor([[rotation.w, rotation.x, rotation.y, rotation.z]], dtype=torch.float64)
    t = torch.tensor([[translation.x, translation.y, translation.z]], dtype=torch.float64)
    return params_to_pose(q, t)[0].numpy()


def stamped_pose(msg, topic: str) -> np.ndarray:
    """4x4 of a PoseStamped, PoseWithCovarianceStamped, TransformStamped or Odometry message."""
    if hasattr(msg, "transform"):
        return pose_of(msg.transform.translation, msg.transform.rotation)
    pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    if not hasattr(pose, "position"):
        raise DataError(f"{topic}: {type(msg).__name__} is not a pose message (PoseStamped, Odometry, ...)")
    return pose_of(pose.position, pose.orientation)


class TransformTree:
    """Transforms of ``/tf`` and ``/tf_static`` over time; :meth:`pose` composes the chain from a parent frame
    to a child frame at a time stamp, each moving link from its nearest sample."""

    def __init__(self) -> None:
        self.links: dict[str, tuple[str, list[float], list[np.ndarray]]] = {}  # child -> (parent, stamps, poses)

    @staticmethod
    def name(frame: str) -> str:
        return frame.lstrip("/")  # ROS 1 frames may start with "/", ROS 2 frames may not

    def add(self, msg, static: bool) -> None:
        """Every transform of a ``tf2_msgs/TFMessage`` (``/tf_static``: valid at all times)."""
        for transform in msg.transforms:
            parent, child = self.name(transform.header.frame_id), self.name(transform.child_frame_id)
            stamp = transform.header.stamp
            when = float("-inf") if static else stamp.sec + stamp.nanosec * 1e-9
            _, stamps, poses = self.links.setdefault(child, (parent, [], []))
            stamps.append(when)
            poses.append(stamped_pose(transform, "/tf"))

    def pose(self, parent: str, child: str, stamp: float, max_dt: float) -> np.ndarray | None:
        """Pose of ``child`` in ``parent`` at ``stamp`` (None if a moving link has no sample within ``max_dt``)."""
        parent, frame, pose = self.name(parent), self.name(child), np.eye(4)
        while frame != parent:
            if frame not in self.links:
                return None
            up, stamps, poses = self.links[frame]
            gaps = np.abs(np.asarray(stamps) - stamp)
            nearest = int(np.argmin(gaps))
            if np.isfinite(stamps[nearest]) and gaps[nearest] > max_dt:
                return None
            pose, frame = poses[nearest] @ pose, up
        return pose

    def frames(self) -> list[str]:
        return sorted(set(self.links) | {parent for parent, _, _ in self.links.values()})
