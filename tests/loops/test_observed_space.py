"""The observed space tracking draws its rays from: a camera facing a wall, moved sideways by half its view, keeps
the pixels on the half of the wall the keyframe saw (a known answer from the geometry), falls back to every
pixel when too few look into observed space, and follows the keyframes' poses after a reset."""

from __future__ import annotations

import pytest
import torch

from mute_slam.errors import DataError
from mute_slam.geometry import backproject
from mute_slam.keyframes import KeyframeStore, valid_pixels
from mute_slam.loops.config import TrackingConfig
from mute_slam.loops.observed_space import ObservedSpace, voxel_keys
from mute_slam.loops.tracking_loop import TrackingLoop
from mute_slam.structures import Camera, Frame
from mute_slam.trajectory import Trajectory

# 90 degrees across: at 2.02 m a camera sees the wall z = 2.02 over 4 m in x, its pixels 6.3 cm apart there, so
# every 10 cm cell of the wall it sees holds one of its points (and z = 2.02 is inside one cell).
CAMERA = Camera(64, 48, 32.0, 32.0, 31.5, 23.5)
DEPTH = 2.02
VOXEL = 0.1


def _frame(index: int, x: float) -> Frame:
    pose = torch.eye(4)
    pose[0, 3] = x
    return Frame(index, torch.zeros(48, 64, 3), torch.full((48, 64), DEPTH), CAMERA, pose)


def _observed(*keyframes: Frame) -> tuple[ObservedSpace, KeyframeStore, Trajectory]:
    store, trajectory = KeyframeStore(), Trajectory()
    for frame in keyframes:
        store.add(frame, 8192, torch.Generator().manual_seed(0))  # every pixel of 64 x 48
        trajectory.record(frame, frame.pose)
    space = ObservedSpace(VOXEL)
    space.update(store, trajectory)
    return space, store, trajectory


def _wall_x(pixels: torch.Tensor, frame: Frame) -> torch.Tensor:
    return backproject(pixels.float(), frame.depth[pixels[:, 1], pixels[:, 0]], CAMERA, frame.pose)[:, 0]


def test_keys_name_cells():
    points = torch.tensor([[0.01, 0.01, 0.01], [0.08, 0.02, 0.099], [0.12, 0.01, 0.01], [-0.01, 0.01, 0.01]])
    keys = voxel_keys(points, VOXEL)
    assert keys[0] == keys[1] and len(set(keys.tolist())) == 3


def test_a_view_moved_half_its_width_keeps_the_half_the_keyframe_saw():
    """The keyframe at x = 0 saw the wall over x in [-1.99, 1.99], so the cells up to x = 2; from x = 2 the camera
    sees [0.01, 3.99]. The kept pixels are exactly those on x < 2, half the view."""
    space, _, _ = _observed(_frame(0, 0.0))
    current = _frame(1, 2.0)
    pixels = valid_pixels(current)
    kept = space.select(pixels, current.depth, CAMERA, current.pose)
    assert torch.equal(kept, pixels[_wall_x(pixels, current) < 2.0])
    assert kept.shape[0] == pixels.shape[0] // 2


def test_a_view_mostly_of_new_space_keeps_every_pixel():
    """From x = 3.7 only a sliver of the view (x < 2) was observed, under the 30 % share: every pixel stays."""
    space, _, _ = _observed(_frame(0, 0.0))
    current = _frame(1, 3.7)
    pixels = valid_pixels(current)
    inside = space.contains(backproject(pixels.float(), current.depth[pixels[:, 1], pixels[:, 0]], CAMERA,
                                        current.pose))
    assert 0 < float(inside.float().mean()) < 0.3
    assert torch.equal(space.select(pixels, current.depth, CAMERA, current.pose), pixels)


def test_update_adds_new_keyframes_once_and_reset_follows_moved_poses():
    space, store, trajectory = _observed(_frame(0, 0.0))
    cells = space.keys.numel()
    space.update(store, trajectory)
    assert space.keys.numel() == cells  # nothing new
    far = _frame(5, 10.0)
    store.add(far, 8192, torch.Generator().manual_seed(0))
    trajectory.record(far, far.pose)
    space.update(store, trajectory)
    assert space.keys.numel() == 2 * cells  # the second wall is 6 m from the first: no shared cell
    moved = far.pose.clone()
    moved[0, 3] = 20.0
    trajectory.record(far, moved)  # a loop closure moved keyframe 5
    probe = torch.tensor([[10.05, 0.05, DEPTH], [20.05, 0.05, DEPTH]])
    assert space.contains(probe).tolist() == [True, False]
    space.reset()
    assert not space.contains(probe).any()
    space.update(store, trajectory)
    assert space.contains(probe).tolist() == [False, True]


def test_tracking_draws_its_rays_from_the_observed_pixels():
    space, _, _ = _observed(_frame(0, 0.0))
    current = _frame(1, 2.0)
    tracking = TrackingLoop(TrackingConfig(rays=500, border=0))
    tracking.setup(None, None, current, current.pose, torch.Generator().manual_seed(0), observed=space)
    tracking.reset()
    assert float(_wall_x(tracking.uv, current).max()) < 2.0
    tracking.setup(None, None, current, current.pose, torch.Generator().manual_seed(0))
    tracking.reset()
    assert float(_wall_x(tracking.uv, current).max()) > 3.0


def test_a_cell_size_of_zero_or_less_is_refused():
    with pytest.raises(DataError, match="tracking.observed_voxel"):
        ObservedSpace(-0.05)


def test_the_checkpointed_cells_come_back():
    space, _, _ = _observed(_frame(0, 0.0))
    restored = ObservedSpace(VOXEL)
    restored.load_state_dict(space.state_dict())
    assert torch.equal(restored.keys, space.keys) and restored.seen == {0}
    restored.load_state_dict({})  # a checkpoint from before the option: rebuilt on the next update
    assert restored.keys.numel() == 0 and not restored.seen
