"""One Lightning data module per data set: the options a config names under ``data.init_args``.

Each module takes its data set's own options, with the data set's names and defaults, and hands the frame
options every data set shares (``max_frames``, ``stride``, ``resize``, ``crop_edge``) on through
``**frame_options`` to :class:`mute_slam.data.FrameDataModule`, which declares them once.
"""

from __future__ import annotations

from typing import Literal

from mute_slam.data.apartment import APARTMENT_DEPTH_SCALE, ApartmentDataset
from mute_slam.data.base import FrameDataset
from mute_slam.data.datamodule import FrameDataModule
from mute_slam.data.folder import FolderDataset
from mute_slam.data.live import LiveStream
from mute_slam.data.replica import ReplicaDataset
from mute_slam.data.rosbag import TUM_CAMERA_INFO_TOPIC, TUM_COLOR_TOPIC, TUM_DEPTH_TOPIC, RosbagDataset
from mute_slam.data.scannet import SCANNET_DEPTH_SCALE, ScanNetDataset
from mute_slam.data.seven_scenes import SEVEN_SCENES_DEPTH_SCALE, SevenScenesDataset
from mute_slam.data.synthetic import SyntheticDataset
from mute_slam.data.tum import TUM_DEPTH_SCALE, TUMDataset
from mute_slam.errors import DataError


class SyntheticDataModule(FrameDataModule):
    """The embedded synthetic scenes (generated on first use, cached under ``root``).

    Args:
        scene: ``room`` or ``apartment``.
        frames: frames to render.
        width, height: image size.
        seed: scene, trajectory and noise seed.
        noise: sensor model on or off.
        path: ``default`` or ``loop`` (a tour that crosses itself and returns to its start).
        root: cache folder (default ``$MUTE_SLAM_CACHE/synthetic`` or ``~/.cache/mute_slam/synthetic``).
    """

    def __init__(self, scene: Literal["room", "apartment"] = "room", frames: int = 300, width: int = 640,
                 height: int = 480, seed: int = 0, noise: bool = True, root: str | None = None,
                 path: Literal["default", "loop"] = "default", **frame_options) -> None:
        super().__init__(**frame_options)
        self.scene, self.frames, self.width, self.height = scene, frames, width, height
        self.seed, self.noise, self.root, self.path = seed, noise, root, path

    def make_dataset(self) -> FrameDataset:
        return SyntheticDataset(self.scene, self.frames, self.width, self.height, self.seed, self.noise,
                                self.root, self.path, **self.frame_options)


class ReplicaDataModule(FrameDataModule):
    """A Replica sequence (NICE-SLAM layout) or a sequence written by ``mute-slam synth``.

    Args:
        root: the sequence folder (with ``results/`` and ``traj.txt``).
        depth_scale: raw depth units per metre, winning over cam_params.json's; null = cam_params.json's
            ``scale``, else 6553.5.
    """

    def __init__(self, root: str = "data/Replica/room0", depth_scale: float | None = None,
                 **frame_options) -> None:
        super().__init__(**frame_options)
        self.root, self.depth_scale = root, depth_scale

    def make_dataset(self) -> FrameDataset:
        return ReplicaDataset(self.root, depth_scale=self.depth_scale, **self.frame_options)


class ScanNetDataModule(FrameDataModule):
    """A ScanNet scene exported by SensReader (``color/``, ``depth/``, ``pose/``, ``intrinsic/``).

    Args:
        root: the scene folder (with or without a ``frames/`` level).
        depth_scale: raw depth units per metre.
    """

    def __init__(self, root: str = "data/scannet/scene0000_00", depth_scale: float = SCANNET_DEPTH_SCALE,
                 **frame_options) -> None:
        super().__init__(**frame_options)
        self.root, self.depth_scale = root, depth_scale

    def make_dataset(self) -> FrameDataset:
        return ScanNetDataset(self.root, self.depth_scale, **self.frame_options)


class TUMDataModule(FrameDataModule):
    """A TUM RGB-D sequence (``rgb.txt``, ``depth.txt``, ``groundtruth.txt``).

    Args:
        root: the sequence folder.
        sensor: ``fr1``, ``fr2``, ``fr3`` or ``auto`` (from the folder name).
        intrinsics: ``[fx, fy, cx, cy]`` overriding the sensor's.
        distortion: ``[k1, k2, p1, p2, k3]`` overriding the sensor's (``[]`` for none).
        depth_scale: raw depth units per metre.
        max_dt: rgb-to-pose association tolerance in seconds (the peers' 0.08).
        max_dt_depth: rgb-to-depth tolerance in seconds; pairs are one to one as TUM's ``associate.py`` (0.02).
    """

    def __init__(self, root: str = "data/TUM_RGBD/rgbd_dataset_freiburg1_desk", sensor: str = "auto",
                 intrinsics: list[float] | None = None, distortion: list[float] | None = None,
                 depth_scale: float = TUM_DEPTH_SCALE, max_dt: float = 0.08, max_dt_depth: float = 0.02,
                 **frame_options) -> None:
        super().__init__(**frame_options)
        self.root, self.sensor, self.intrinsics, self.distortion = root, sensor, intrinsics, distortion
        self.depth_scale, self.max_dt, self.max_dt_depth = depth_scale, max_dt, max_dt_depth

    def make_dataset(self) -> FrameDataset:
        return TUMDataset(self.root, self.sensor, self.intrinsics, self.distortion, self.depth_scale, self.max_dt,
                          self.max_dt_depth, **self.frame_options)


class RosbagDataModule(FrameDataModule):
    """An RGB-D sequence in a ROS 1 ``.bag`` or a ROS 2 bag (sqlite3 or mcap); ``mute-slam bag-info`` lists
    its topics.

    Args:
        root: the ``.bag`` file or ROS 2 bag folder.
        color_topic: colour images (Image or CompressedImage).
        depth_topic: depth images registered to colour (16UC1 raw units, 32FC1 metres).
        camera_info_topic: CameraInfo of the colour camera.
        intrinsics: ``[fx, fy, cx, cy]`` overriding the camera info.
        distortion: ``[k1, k2, p1, p2, k3]`` overriding the camera info's (``[]`` for none).
        depth_scale: raw units per metre of 16-bit depth.
        pose_topic: ground-truth pose topic (PoseStamped, Odometry, ...); null = /tf if the bag has it.
        tf_parent: the /tf frame ground truth is in.
        tf_child: the /tf frame of the colour camera (optical frame, OpenCV axes).
        max_dt: colour-to-pose tolerance in seconds.
        max_dt_depth: colour-to-depth tolerance in seconds (one to one, as TUM's associate.py).
    """

    def __init__(self, root: str = "data/rgbd_dataset_freiburg1_xyz.bag", color_topic: str = TUM_COLOR_TOPIC,
                 depth_topic: str = TUM_DEPTH_TOPIC, camera_info_topic: str = TUM_CAMERA_INFO_TOPIC,
                 intrinsics: list[float] | None = None, distortion: list[float] | None = None,
                 depth_scale: float = 1000.0, pose_topic: str | None = None, tf_parent: str = "/world",
                 tf_child: str = "/kinect", max_dt: float = 0.08, max_dt_depth: float = 0.02,
                 **frame_options) -> None:
        super().__init__(**frame_options)
        self.bag_options = dict(root=root, color_topic=color_topic, depth_topic=depth_topic,
                                camera_info_topic=camera_info_topic, intrinsics=intrinsics, distortion=distortion,
                                depth_scale=depth_scale, pose_topic=pose_topic, tf_parent=tf_parent,
                                tf_child=tf_child, max_dt=max_dt, max_dt_depth=max_dt_depth)

    def make_dataset(self) -> FrameDataset:
        return RosbagDataset(**self.bag_options, **self.frame_options)


class ApartmentDataModule(FrameDataModule):
    """NICE-SLAM's Apartment (Azure Kinect ``color/``, ``depth/``, ``scene/trajectory.log``).

    Args:
        root: the sequence folder.
        intrinsics: ``[fx, fy, cx, cy]`` of another Azure Kinect capture (default: the Apartment calibration).
        depth_scale: raw depth units per metre.
    """

    def __init__(self, root: str = "data/Apartment", intrinsics: list[float] | None = None,
                 depth_scale: float = APARTMENT_DEPTH_SCALE, **frame_options) -> None:
        super().__init__(**frame_options)
        self.root, self.intrinsics, self.depth_scale = root, intrinsics, depth_scale

    def make_dataset(self) -> FrameDataset:
        return ApartmentDataset(self.root, self.intrinsics, self.depth_scale, **self.frame_options)


class SevenScenesDataModule(FrameDataModule):
    """A 7-Scenes ``seq-XX`` folder.

    Args:
        root: the sequence folder.
        depth_scale: raw depth units per metre.
    """

    def __init__(self, root: str = "data/7scenes/chess/seq-01", depth_scale: float = SEVEN_SCENES_DEPTH_SCALE,
                 **frame_options) -> None:
        super().__init__(**frame_options)
        self.root, self.depth_scale = root, depth_scale

    def make_dataset(self) -> FrameDataset:
        return SevenScenesDataset(self.root, self.depth_scale, **self.frame_options)


class FolderDataModule(FrameDataModule):
    """Your own sensor in the plain folder layout of :class:`mute_slam.data.FolderDataset`.

    Args:
        root: the folder (``color/``, ``depth/``, ``intrinsics.json``, optional ``poses.txt``).
    """

    def __init__(self, root: str = "data/my_sequence", **frame_options) -> None:
        super().__init__(**frame_options)
        self.root = root

    def make_dataset(self) -> FrameDataset:
        return FolderDataset(self.root, **self.frame_options)


class RealSenseDataModule(FrameDataModule):
    """A live Intel RealSense camera (``pyrealsense2``: ``pip install 'mute-slam[realsense]'``): colour and
    depth at one mode, depth aligned to colour, intrinsics and depth scale from the device. The camera does not
    wait for SLAM: frames that arrive while one is processed are dropped (the newest wins), counted in the
    progress bar and ``metrics.json``. Ctrl-C ends the run as at the end of a sequence.

    Args:
        width, height, fps: the stream mode (``rs-enumerate-devices`` lists a camera's).
        serial: which camera (default: the first one found).
        timeout: seconds without a frame before the run stops with an error.
        max_frames: end after this many processed frames (None: until Ctrl-C).
    """

    def __init__(self, width: int = 640, height: int = 480, fps: int = 30, serial: str | None = None,
                 timeout: float = 5.0, max_frames: int | None = None) -> None:
        super().__init__(max_frames=max_frames, realtime=True, fps=float(fps))
        self.options = dict(width=width, height=height, fps=fps, serial=serial, timeout=timeout)
        self.device = None  # an ``rs.device`` to use instead of looking one up (tests: a software device)
        self.camera = None

    @property
    def frame_count(self) -> int | None:
        return self.max_frames

    @property
    def gt_mesh_path(self):
        return None

    def make_dataset(self) -> FrameDataset:
        raise DataError("a live RealSense run has no recorded frames to read again")

    def setup(self, stage: str | None = None) -> None:
        if self.camera is None:
            from mute_slam.data.realsense import RealSenseCamera

            self.camera = RealSenseCamera(**self.options, device=self.device)
            self.camera.start()

    def train_dataloader(self) -> LiveStream:
        if self._stream is None:
            self._stream = LiveStream(self.camera.read, self.max_frames, timeout=self.options["timeout"])
        return self._stream

    def teardown(self, stage: str | None = None) -> None:
        if self._stream is not None:
            self._stream.stop()
        if self.camera is not None:
            self.camera.stop()
