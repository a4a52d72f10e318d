"""The SLAM loop and its three phase loops (tracking, mapping, bundle adjustment)."""

from mute_slam.loops.base import Loop, Progress
from mute_slam.loops.bundle_adjustment_loop import BundleAdjustmentLoop
from mute_slam.loops.config import (BundleAdjustmentConfig, ConcurrencyConfig, LoopClosureConfig, MappingConfig,
                                    RelocalisationConfig, TrackingConfig)
from mute_slam.loops.mapping_loop import MappingLoop
from mute_slam.loops.slam_loop import SLAMLoop
from mute_slam.loops.tracking_loop import TrackingLoop

__all__ = ["BundleAdjustmentConfig", "BundleAdjustmentLoop", "ConcurrencyConfig", "Loop", "LoopClosureConfig",
           "MappingConfig", "MappingLoop", "Progress", "RelocalisationConfig", "SLAMLoop", "TrackingConfig", "TrackingLoop"]
