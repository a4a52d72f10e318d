"""The trajectory store: which frames have a usable ground-truth pose."""

from __future__ import annotations

import torch

from mute_slam.structures import Camera, Frame
from mute_slam.trajectory import Trajectory


def test_known_marks_frames_with_finite_ground_truth_in_frame_order():
    trajectory, camera = Trajectory(), Camera(4, 3, 1.0, 1.0, 1.5, 1.0)
    poses = {3: torch.eye(4), 0: torch.eye(4), 2: torch.full((4, 4), float("nan")), 1: None}  # ScanNet has inf/nan
    for index, pose in poses.items():
        trajectory.record(Frame(index, torch.zeros(3, 4, 3), torch.zeros(3, 4), camera, pose), torch.eye(4))
    assert trajectory.known().tolist() == [True, False, False, True]
    assert Trajectory().known().shape == (0,)
