"""Sub-map allocation and keyframing: the paper's rules on constructed frames."""

from __future__ import annotations

import pytest
import torch

from mute_slam.keyframes import KeyframeStore
from mute_slam.keyframing import Keyframing
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.structures import Camera, Frame
from mute_slam.system import MuteSLAM

CAMERA = Camera(32, 24, 30.0, 30.0, 15.5, 11.5)


def _wall_frame(index: int, x: float, depth: float = 2.0) -> Frame:
    """A camera at (x, 0, 0) looking down +z at a wall ``depth`` away."""
    pose = torch.eye(4)
    pose[0, 3] = x
    return Frame(index, torch.full((24, 32, 3), 0.5), torch.full((24, 32), depth), CAMERA, pose)


ALLOCATION = SubmapAllocation(threshold=0.25, expand=1.0, samples=500)


def _allocate(scene, optimiser: MapOptimiser, frame: Frame) -> bool:
    """What the SLAM loop does after tracking: ask the policy, create the sub-map it asks for."""
    bound = ALLOCATION.new_bound(scene.multimap, frame, frame.pose, torch.Generator().manual_seed(0))
    if bound is not None:
        scene.multimap.add_submap(bound)
        optimiser.add_submap(len(scene.multimap) - 1)
    return bound is not None


def test_first_frame_creates_a_box_around_its_points_and_camera():
    system = MuteSLAM()
    assert _allocate(system.scene, system.map_optimiser, _wall_frame(0, 0.0))
    lo, hi = system.scene.multimap.submaps[0].bound
    # Points span x,y = +-depth*half-width/f on the wall at z = 2; camera at the origin; expanded by 1 m.
    assert torch.allclose(lo, torch.tensor([-2.0 * 15.5 / 30 - 1, -2.0 * 11.5 / 30 - 1, -1.0]), atol=1e-4)
    assert torch.allclose(hi, torch.tensor([2.0 * 15.5 / 30 + 1, 2.0 * 11.5 / 30 + 1, 3.0]), atol=1e-4)


def test_new_submap_only_when_enough_points_are_outside():
    system = MuteSLAM()
    for index, x in enumerate([0.0, 0.5, 4.0]):
        created = _allocate(system.scene, system.map_optimiser, _wall_frame(index, x))
        assert created == (index != 1), index
    assert len(system.scene.multimap) == 2
    lo, hi = system.scene.multimap.submaps[1].bound
    # Box of the outside points and the camera (x = 4), expanded by 1 m.
    assert abs(float(hi[0]) - (4.0 + 2.0 * 15.5 / 30 + 1.0)) < 1e-5 and abs(float(lo[2]) + 1.0) < 1e-6
    assert system.map_optimiser.group_names == ["decoders", "submap0", "submap1"]
    tables = {id(p) for p in system.scene.multimap.submaps[1].parameters()}
    assert {id(p) for p in system.map_optimiser.optimizer.param_groups[2]["params"]} == tables


def test_depth_factor_allocates_for_far_bounds_beyond_every_box():
    """A wall 0.4 m inside the box's far face (z = 3): its surface points are inside, its rays' far bounds at
    1.2 x 2.6 m are not. Counting surface points (the paper) allocates nothing; counting far bounds does, with
    the box around them."""
    multimap = MuteSLAM().scene.multimap
    multimap.add_submap(torch.tensor([[-5.0, -5.0, -1.0], [5.0, 5.0, 3.0]]))
    frame, generator = _wall_frame(1, 0.0, depth=2.6), torch.Generator().manual_seed(0)
    assert SubmapAllocation(expand=1.0).new_bound(multimap, frame, frame.pose, generator) is None
    bound = SubmapAllocation(expand=1.0, depth_factor=1.2).new_bound(multimap, frame, frame.pose, generator)
    assert bound is not None and float(bound[1, 2]) == pytest.approx(1.2 * 2.6 + 1.0)


def test_keyframes_every_k_and_on_submap_creation():
    keyframing, store = Keyframing(every=5, pixels=100), KeyframeStore()
    for i in range(11):
        if keyframing.due(i, created_submap=(i == 7), keyframes=store):
            store.add(_wall_frame(i, 0.0), keyframing.pixels)
    assert store.indices == [0, 5, 7, 10]
    assert store.keyframes[0].uv.shape == (100, 2)
    assert not keyframing.due(5, created_submap=True, keyframes=store)  # already a keyframe
