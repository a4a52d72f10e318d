"""RGB-D sequences in ROS bags: ROS 1 ``.bag`` files and ROS 2 bags (sqlite3 or mcap folders), read with the
pure-Python ``rosbags`` package (no ROS install)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.data.base import DataError, FrameDataset, undistort_color
from mute_slam.data.rosbag_messages import (
    TransformTree,
    camera_info,
    decode_color,
    decode_depth,
    header_stamp,
    stamped_pose,
)
from mute_slam.data.tum import associate, nearest
from mute_slam.structures import Camera

# The topics of the TUM RGB-D benchmark's published bags.
TUM_COLOR_TOPIC = "/camera/rgb/image_color"
TUM_DEPTH_TOPIC = "/camera/depth/image"
TUM_CAMERA_INFO_TOPIC = "/camera/rgb/camera_info"


def open_bag(path: Path):
    """An open ``rosbags`` reader of a ROS 1 bag or a ROS 2 bag folder (DataError naming the path)."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise DataError(f"ROS bag not found: {path}")
    try:
        reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except (AnyReaderError, OSError, ValueError) as error:
        raise DataError(f"{path}: not a readable ROS bag ({error})") from None
    return reader


def describe_topics(reader) -> str:
    """``/topic (type, N messages)``, one per topic, for messages and ``mute-slam bag-info``."""
    return ", ".join(f"{name} ({info.msgtype}, {info.msgcount})" for name, info in sorted(reader.topics.items()))


class RosbagDataset(FrameDataset):
    """An RGB-D sequence in a ROS 1 or ROS 2 bag.

    Colour (``sensor_msgs/Image`` rgb8, bgr8, rgba8, bgra8, mono8, or ``CompressedImage``) and depth (16UC1 /
    mono16 raw units, 32FC1 metres, or compressed) are paired one to one by header stamp, closest first,
    within ``max_dt_depth`` (as TUM's ``associate.py``). Intrinsics and distortion come from the
    ``sensor_msgs/CameraInfo`` topic unless given; colour is undistorted with them. Ground truth, optional,
    is the nearest pose within ``max_dt`` from ``pose_topic`` (PoseStamped, PoseWithCovarianceStamped,
    TransformStamped, Odometry) or, without one, the ``/tf`` chain from ``tf_parent`` to ``tf_child`` (the
    child must be the colour camera's optical frame: OpenCV axes). Frames keep their colour header stamps.

    Args:
        root: the ``.bag`` file or the ROS 2 bag folder.
        color_topic, depth_topic, camera_info_topic: the topics (default: the TUM RGB-D bags').
        intrinsics: ``[fx, fy, cx, cy]`` overriding the camera info.
        distortion: ``[k1, k2, p1, p2, k3]`` overriding the camera info's; ``[]`` for none.
        depth_scale: raw units per metre of 16-bit depth (32FC1 is in metres).
        pose_topic: ground-truth pose topic; None = ``/tf`` if the bag has it.
        tf_parent, tf_child: the ``/tf`` frames of the ground truth (TUM: ``/world`` to ``/kinect``).
        max_dt: colour-to-pose tolerance in seconds; max_dt_depth: colour-to-depth tolerance.
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset`.
    """

    def __init__(self, root: str | Path, color_topic: str = TUM_COLOR_TOPIC, depth_topic: str = TUM_DEPTH_TOPIC,
                 camera_info_topic: str = TUM_CAMERA_INFO_TOPIC, intrinsics: list[float] | None = None,
                 distortion: list[float] | None = None, depth_scale: float = 1000.0, pose_topic: str | None = None,
                 tf_parent: str = "/world", tf_child: str = "/kinect", max_dt: float = 0.08,
                 max_dt_depth: float = 0.02, stride: int = 1, max_frames: int | None = None,
                 resize: tuple[int, int] | None = None, crop_edge: int = 0) -> None:
        super().__init__(stride, max_frames, resize, crop_edge)
        self.root = Path(root)
        self.reader = open_bag(self.root)
        self.ros2 = self.reader.is2
        self.color_topic, self.depth_topic = color_topic, depth_topic
        color, depth = self._index(color_topic, "color_topic"), self._index(depth_topic, "depth_topic")
        pairs = associate(color[:, 0], depth[:, 0], max_dt_depth)
        if not len(pairs[0]):
            raise DataError(f"{self.root}: no {color_topic} image has a {depth_topic} image within {max_dt_depth} s")
        self.color_messages, self.depth_messages = color[pairs[0]], depth[pairs[1]]
        self.timestamps = self.color_messages[:, 0]
        self.depth_scale, self.depth_scale_source = float(depth_scale), "--data.depth_scale"
        self.camera, self.distortion = self._calibration(camera_info_topic, intrinsics, distortion)
        self.poses = self._ground_truth(pose_topic, tf_parent, tf_child, max_dt)

    # ------------------------------------------------------------------------------------ reading the bag
    def _connections(self, topic: str, option: str):
        found = [c for c in self.reader.connections if c.topic == topic]
        if not found:
            raise DataError(f"{self.root}: no topic {topic} (--data.{option}); the bag has: "
                            f"{describe_topics(self.reader)}")
        return found

    def _index(self, topic: str, option: str) -> np.ndarray:
        """(N, 2) float64 (header stamp, bag time in ns) of a topic's messages, in header-stamp order."""
        rows = [(header_stamp(raw, self.ros2), t) for _, t, raw in
                self.reader.messages(connections=self._connections(topic, option))]
        rows.sort()
        return np.asarray(rows, dtype=np.float64).reshape(-1, 2)

    def _message(self, topic: str, option: str, row: np.ndarray):
        """The message of ``topic`` with header stamp and bag time ``row``."""
        t = int(row[1])
        for connection, _, raw in self.reader.messages(self._connections(topic, option), start=t, stop=t + 1):
            if header_stamp(raw, self.ros2) == row[0]:
                return self.reader.deserialize(raw, connection.msgtype)
        raise DataError(f"{self.root}: the {topic} message at {row[0]:.6f} s could not be read again")

    def _first(self, topic: str, option: str):
        for connection, _, raw in self.reader.messages(self._connections(topic, option)):
            return self.reader.deserialize(raw, connection.msgtype)
        raise DataError(f"{self.root}: topic {topic} (--data.{option}) has no messages")

    def _calibration(self, topic: str, intrinsics, distortion):
        if intrinsics is not None and len(intrinsics) != 4:
            raise DataError(f"intrinsics must be [fx, fy, cx, cy], got {intrinsics}")
        if distortion is not None and len(distortion) not in (0, 4, 5, 8):
            raise DataError(f"distortion must be [k1, k2, p1, p2, k3] (or []), got {distortion}")
        height, width = decode_color(self._first(self.color_topic, "color_topic"), self.color_topic).shape[:2]
        if intrinsics is None or distortion is None:
            if not any(c.topic == topic for c in self.reader.connections):
                raise DataError(f"{self.root}: no camera info topic {topic} (--data.camera_info_topic); give "
                                f"--data.intrinsics [fx, fy, cx, cy] (the bag has: {describe_topics(self.reader)})")
            info_width, info_height, k, d = camera_info(self._first(topic, "camera_info_topic"))
            if (info_width, info_height) != (width, height):
                raise DataError(f"{topic}: camera info is for {info_width}x{info_height} images, "
                                f"{self.color_topic} has {width}x{height}")
            intrinsics = k if intrinsics is None else intrinsics
            distortion = d if distortion is None else distortion
        dist = tuple(float(v) for v in distortion) if any(distortion) else None
        return Camera(width, height, *map(float, intrinsics)), dist

    def _ground_truth(self, pose_topic, parent: str, child: str, max_dt: float) -> np.ndarray | None:
        topics = self.reader.topics
        if pose_topic is not None:  # one pass: stamps and poses
            stamps, poses = [], []
            for connection, _, raw in self.reader.messages(self._connections(pose_topic, "pose_topic")):
                stamps.append(header_stamp(raw, self.ros2))
                poses.append(stamped_pose(self.reader.deserialize(raw, connection.msgtype), pose_topic))
            index, gap = nearest(np.asarray(stamps), self.timestamps)
            return np.stack([poses[i] if g < max_dt else np.full((4, 4), np.nan) for i, g in zip(index, gap)])
        if "/tf" not in topics:
            return None
        tree = TransformTree()
        for topic, static in (("/tf", False), ("/tf_static", True)):
            if topic in topics:
                for connection, _, raw in self.reader.messages(self._connections(topic, "tf_child")):
                    tree.add(self.reader.deserialize(raw, connection.msgtype), static)
        poses = [tree.pose(parent, child, stamp, max_dt) for stamp in self.timestamps]
        if all(p is None for p in poses):
            raise DataError(f"{self.root}: /tf has no chain from {parent} to {child} (--data.tf_parent, "
                            f"--data.tf_child) near the images; its frames: {', '.join(tree.frames())}")
        return np.stack([np.full((4, 4), np.nan) if p is None else p for p in poses])

    # ------------------------------------------------------------------------------------ FrameDataset
    def raw_length(self) -> int:
        return len(self.color_messages)

    def source(self, raw_index: int) -> str:
        return f"{self.root} {self.depth_topic} at {self.depth_messages[raw_index, 0]:.6f} s"

    def read(self, raw_index: int):
        color = decode_color(self._message(self.color_topic, "color_topic", self.color_messages[raw_index]),
                             self.color_topic)
        depth_msg = self._message(self.depth_topic, "depth_topic", self.depth_messages[raw_index])
        depth = decode_depth(depth_msg, self.depth_topic, self.depth_scale)
        if getattr(depth_msg, "encoding", "") == "32FC1":
            self.depth_scale, self.depth_scale_source = 1.0, f"{self.depth_topic} is 32FC1 metres"
        if depth.shape != color.shape[:2]:
            raise DataError(f"{self.depth_topic}: depth is {depth.shape[1]}x{depth.shape[0]}, colour "
                            f"{color.shape[1]}x{color.shape[0]}; mute-slam needs depth registered to colour")
        pose = None if self.poses is None else self.poses[raw_index]
        return undistort_color(color, self.camera, self.distortion), depth, self.camera, pose, \
            float(self.timestamps[raw_index])
