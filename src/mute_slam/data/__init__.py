"""Data-set readers; every one yields :class:`mute_slam.structures.Frame`."""

from mute_slam.data.base import DataError, FrameDataset
from mute_slam.data.datamodule import FrameDataModule, FrameStream, ReplicaDataModule, SyntheticDataModule
from mute_slam.data.replica import ReplicaDataset
from mute_slam.data.synthetic import SyntheticDataset

__all__ = ["DataError", "FrameDataModule", "FrameDataset", "FrameStream", "ReplicaDataModule", "ReplicaDataset",
           "SyntheticDataModule", "SyntheticDataset"]
