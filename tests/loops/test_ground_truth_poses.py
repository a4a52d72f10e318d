"""Mapping with ground-truth poses: the trajectory is the ground truth, untouched by mapping and BA."""

from __future__ import annotations

import pytest
import torch

from mute_slam.data import SyntheticDataset
from mute_slam.errors import DataError
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.system import MuteSLAM


def test_ground_truth_poses_stay_exact_through_mapping_and_ba(tmp_path):
    data = SyntheticDataset("room", 4, 48, 36, root=tmp_path)
    model = MuteSLAM(tracking=TrackingConfig(ground_truth_poses=True),
                     mapping=MappingConfig(every=1, first_iters=2, iters=2, rays=200),
                     bundle_adjustment=BundleAdjustmentConfig(every=2, min_keyframes=1, iters=2, rays=200))
    for i in range(4):
        model.step(data[i])
    assert model.slam_loop.bundle_adjustment.iteration == 2  # BA ran (and moved the map, not the poses)
    for i in range(4):
        assert torch.equal(model.state.trajectory.pose(i), data[i].pose), (i, model.state.trajectory.pose(i) - data[i].pose)
    frame = data[0]
    frame.index, frame.pose = 4, None
    with pytest.raises(DataError, match="frame 4 .*has no ground-truth pose; tracking.ground_truth_poses"):
        model.step(frame)
