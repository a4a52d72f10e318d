"""Data-set readers; every one yields :class:`mute_slam.structures.Frame`."""

from mute_slam.data.base import DataError, FrameDataset
from mute_slam.data.replica import ReplicaDataset
from mute_slam.data.synthetic import SyntheticDataset

__all__ = ["DataError", "FrameDataset", "ReplicaDataset", "SyntheticDataset"]
