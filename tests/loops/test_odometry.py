"""Depth odometry for tracking's initial pose: frame-to-frame ICP against the ground-truth motion of the
synthetic room, its refusals, and its place in the SLAM loop (the guess it hands tracking, checkpoints)."""

from __future__ import annotations

import math

import pytest
import torch
import yaml

from conftest import REPO

from mute_slam.data import SyntheticDataset
from mute_slam.geometry import pose_gap
from mute_slam.loops.odometry import DepthOdometry
from mute_slam.run_config import instantiate
from mute_slam.structures import Frame


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    return SyntheticDataset(scene="room", frames=200, width=160, height=120, seed=0, noise=True, max_frames=24,
                            root=tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="module")
def exact_room(tmp_path_factory):
    return SyntheticDataset(scene="room", frames=200, width=160, height=120, seed=0, noise=False, max_frames=12,
                            root=tmp_path_factory.mktemp("cache"))


def _along_the_wall(metres: float, degrees: float) -> torch.Tensor:
    """A sideways shift with a yaw about the camera's vertical axis: the error tracking leaves when one wall
    fills the view (camera axes: x right, y down)."""
    a = math.radians(degrees)
    error = torch.eye(4)
    error[:3, :3] = torch.tensor([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0], [-math.sin(a), 0.0, math.cos(a)]])
    error[0, 3] = metres
    return error


def test_odometry_recovers_the_motion_from_a_guess_off_along_the_wall(room):
    """Frames 20 -> 21 (2 cm apart, noisy depth): a guess 1.5 cm and 0.5 degrees off along the free direction
    comes back to within 2 mm and 0.1 degrees of the ground-truth motion."""
    previous, current = room[20], room[21]
    truth = torch.linalg.inv(previous.pose) @ current.pose
    guess = truth @ _along_the_wall(0.015, 0.5)
    odometry = DepthOdometry()
    odometry.remember(previous)
    motion = odometry.motion(current, guess)
    assert motion is not None
    metres, degrees = pose_gap(truth, motion)
    assert metres < 0.002 and degrees < 0.1, (metres, degrees)
    assert pose_gap(truth, guess)[0] > 0.014


def test_odometry_refuses_without_a_last_frame_or_enough_depth(room):
    """No last frame, or a frame with depth in one corner only: None, so the motion model's guess stands."""
    previous, current = room[20], room[21]
    guess = torch.linalg.inv(previous.pose) @ current.pose
    odometry = DepthOdometry()
    assert odometry.motion(current, guess) is None
    odometry.remember(previous)
    corner = current.depth.clone()
    corner[20:] = 0
    sparse = Frame(current.index, current.rgb, corner, current.camera, current.pose)
    assert odometry.motion(sparse, guess) is None
    odometry.forget()
    assert odometry.motion(current, guess) is None


def _model(odometry: bool):
    torch.manual_seed(0)
    config = yaml.safe_load((REPO / "configs" / "synthetic.yaml").read_text())
    config["model"]["mapping"].update(first_iters=30, iters=5, rays=500)
    config["model"]["tracking"]["odometry"] = odometry
    model, _ = instantiate({key: config[key] for key in ("model", "submaps", "keyframes")})
    return model


def test_tracking_starts_from_the_measured_motion(exact_room):
    """Exact depth: with odometry on, every frame's initial pose lies within 3 mm of where the ground-truth motion
    takes the last tracked pose; the constant-velocity guess, which extrapolates the tracked poses' errors, misses
    by more."""
    room = exact_room
    misses = {}
    for odometry in (False, True):
        model = _model(odometry)
        misses[odometry] = []
        for index in range(12):
            last = model.state.trajectory.last(1)
            model.step(room[index])
            if index >= 2:
                last = last[0]
                truth = last @ torch.linalg.inv(room[index - 1].pose) @ room[index].pose
                misses[odometry].append(pose_gap(truth, model.slam_loop.tracking.initial_pose)[0])
    assert max(misses[True]) < 0.003, misses
    assert sum(misses[True]) < 0.5 * sum(misses[False]), misses


def test_the_last_frame_survives_a_checkpoint(room):
    """The loop's state holds the last frame's points, so a resumed run's first guess is the same."""
    model = _model(odometry=True)
    for index in range(3):
        model.step(room[index])
    state = model.slam_loop.state_dict()
    resumed = _model(odometry=True)
    resumed.slam_loop.load_state_dict(state)
    assert torch.equal(resumed.slam_loop.odometry.previous, model.slam_loop.odometry.previous)
    assert _model(odometry=False).slam_loop.odometry is None
