"""Data-set readers; every one yields :class:`mute_slam.structures.Frame`."""

from mute_slam.data.apartment import ApartmentDataset
from mute_slam.data.base import FrameDataset
from mute_slam.data.datamodule import FrameDataModule, FrameStream
from mute_slam.data.folder import FolderDataset
from mute_slam.data.modules import (
    ApartmentDataModule,
    FolderDataModule,
    RealSenseDataModule,
    ReplicaDataModule,
    RosbagDataModule,
    ScanNetDataModule,
    SevenScenesDataModule,
    SyntheticDataModule,
    TUMDataModule,
)
from mute_slam.data.replica import ReplicaDataset
from mute_slam.data.rosbag import RosbagDataset
from mute_slam.data.scannet import ScanNetDataset
from mute_slam.data.seven_scenes import SevenScenesDataset
from mute_slam.data.synthetic import SyntheticDataset
from mute_slam.data.tum import TUMDataset
from mute_slam.errors import DataError, DataWarning

__all__ = [
    "ApartmentDataModule", "ApartmentDataset", "DataError", "DataWarning", "FolderDataModule", "FolderDataset",
    "FrameDataModule", "FrameDataset", "FrameStream", "RealSenseDataModule", "ReplicaDataModule", "ReplicaDataset", "RosbagDataModule",
    "RosbagDataset", "ScanNetDataModule",
    "ScanNetDataset", "SevenScenesDataModule", "SevenScenesDataset", "SyntheticDataModule", "SyntheticDataset",
    "TUMDataModule", "TUMDataset",
]
