"""Depth odometry for tracking's initial pose: ICP of a keyframe's depth against the ground-truth motion of the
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
from mute_slam.structures import Camera, Frame
from mute_slam.trajectory import Trajectory


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    return SyntheticDataset(scene="room", frames=200, width=160, height=120, seed=0, noise=True, max_frames=30,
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


def _trajectory(*frames: Frame) -> Trajectory:
    trajectory = Trajectory()
    for frame in frames:
        trajectory.record(frame, frame.pose)
    return trajectory


def test_odometry_recovers_the_pose_from_a_guess_off_along_the_wall(room):
    """Keyframe 20, frame 24 (8 cm and 3 degrees apart, noisy depth): a guess 1.5 cm and 0.5 degrees off along
    the free direction comes back to within 2 mm and 0.1 degrees of the ground truth."""
    keyframe, current = room[20], room[24]
    guess = current.pose @ _along_the_wall(0.015, 0.5)
    odometry = DepthOdometry()
    odometry.remember(keyframe)
    pose = odometry.pose(current, guess, _trajectory(keyframe))
    assert pose is not None
    metres, degrees = pose_gap(current.pose, pose)
    assert metres < 0.002 and degrees < 0.1, (metres, degrees)
    assert pose_gap(current.pose, guess)[0] > 0.014


def _textured_wall_frame(index: int, x: float) -> Frame:
    """A camera at (x, 0, 0) facing a textured wall 2 m ahead, square on: its depth is 2 m at every pixel
    wherever the camera is along x, so only the colour tells where it is."""
    camera = Camera(160, 120, 120.0, 120.0, 79.5, 59.5)
    v, u = torch.meshgrid(torch.arange(120.0), torch.arange(160.0), indexing="ij")
    wall_x, wall_y = x + (u - camera.cx) / camera.fx * 2.0, (v - camera.cy) / camera.fy * 2.0
    shade = 0.5 + 0.25 * torch.sin(2 * math.pi * wall_x / 0.25) + 0.2 * torch.cos(2 * math.pi * wall_y / 0.2)
    pose = torch.eye(4)
    pose[0, 3] = x
    return Frame(index, shade[..., None].expand(120, 160, 3).contiguous(), torch.full((120, 160), 2.0), camera, pose)


def test_the_colour_term_recovers_a_sideways_shift_that_depth_alone_cannot_see():
    """A wall square on: a guess 1.5 cm off sideways stays 1.5 cm off with depth alone and comes back to within
    1 mm with the colour term."""
    keyframe, current = _textured_wall_frame(0, 0.0), _textured_wall_frame(5, 0.03)
    guess = current.pose.clone()
    guess[0, 3] -= 0.015
    errors = {}
    for colour in (0.0, 0.032):
        odometry = DepthOdometry(colour)
        odometry.remember(keyframe)
        pose = odometry.pose(current, guess, _trajectory(keyframe))
        assert pose is not None
        errors[colour] = pose_gap(current.pose, pose)[0]
    assert errors[0.0] > 0.014 and errors[0.032] < 0.001, errors


def test_the_pose_follows_the_keyframe_as_mapping_moves_it(room):
    """The keyframe's pose is read from the trajectory at each call: moved by 1 cm there, the frame's moves too."""
    keyframe, current = room[20], room[24]
    odometry = DepthOdometry()
    odometry.remember(keyframe)
    trajectory = _trajectory(keyframe)
    shift = torch.eye(4)
    shift[2, 3] = 0.01
    trajectory.update(keyframe.index, shift @ keyframe.pose)
    pose = odometry.pose(current, shift @ current.pose, trajectory)
    assert pose is not None and pose_gap(shift @ current.pose, pose)[0] < 0.002


def test_odometry_refuses_without_a_keyframe_or_enough_depth(room):
    """No keyframe, or a frame with depth in one corner only: None, so the motion model's guess stands."""
    keyframe, current = room[15], room[16]
    trajectory = _trajectory(keyframe)
    odometry = DepthOdometry()
    assert odometry.pose(current, current.pose, trajectory) is None
    odometry.remember(keyframe)
    corner = current.depth.clone()
    corner[20:] = 0
    sparse = Frame(current.index, current.rgb, corner, current.camera, current.pose)
    assert odometry.pose(sparse, current.pose, trajectory) is None
    assert odometry.pose(current, current.pose, trajectory) is not None


def _model(odometry: bool):
    torch.manual_seed(0)
    config = yaml.safe_load((REPO / "configs" / "synthetic.yaml").read_text())
    config["model"]["mapping"].update(first_iters=30, iters=5, rays=500)
    config["model"]["tracking"]["odometry"] = odometry
    model, _ = instantiate({key: config[key] for key in ("model", "submaps", "keyframes")})
    return model


def test_tracking_starts_from_the_measured_motion(exact_room):
    """Exact depth: with odometry on, every frame's initial pose lies within 3 mm of where the ground-truth motion
    from the last keyframe takes that keyframe's estimated pose; the constant-velocity guess, which extrapolates
    the tracked poses' errors, misses by more."""
    room = exact_room
    misses = {}
    for odometry in (False, True):
        model = _model(odometry)
        misses[odometry] = []
        for index in range(12):
            if index >= 2:
                keyframe = max(model.state.keyframes.indices)
                reference = model.state.trajectory.pose(keyframe)
            model.step(room[index])
            if index >= 2:
                truth = reference @ torch.linalg.inv(room[keyframe].pose) @ room[index].pose
                misses[odometry].append(pose_gap(truth, model.slam_loop.tracking.initial_pose)[0])
    assert max(misses[True]) < 0.003, misses
    assert sum(misses[True]) < 0.5 * sum(misses[False]), misses


def test_the_keyframe_survives_a_checkpoint(room):
    """The loop's state holds the keyframe's points, so a resumed run's first guess is the same."""
    model = _model(odometry=True)
    for index in range(3):
        model.step(room[index])
    state = model.slam_loop.state_dict()
    resumed = _model(odometry=True)
    resumed.slam_loop.load_state_dict(state)
    (index, points, shade) = model.slam_loop.odometry.reference
    (resumed_index, resumed_points, resumed_shade) = resumed.slam_loop.odometry.reference
    assert index == resumed_index == 0 and torch.equal(points, resumed_points) and torch.equal(shade, resumed_shade)
    # A checkpoint from before the colour term (points only) resumes with depth alone until the next keyframe.
    resumed.slam_loop.odometry.load_state_dict({"reference": (index, points)})
    assert resumed.slam_loop.odometry.reference[2] is None
    assert _model(odometry=False).slam_loop.odometry is None
