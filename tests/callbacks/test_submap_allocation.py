"""Sub-map allocation and keyframing: the paper's rules on constructed frames."""

from __future__ import annotations

import torch

from mute_slam.callbacks import Keyframing, SubmapAllocation
from mute_slam.components import TSDFRenderer
from mute_slam.structures import Camera, Frame
from mute_slam.system import MuteSLAM

CAMERA = Camera(32, 24, 30.0, 30.0, 15.5, 11.5)


def _wall_frame(index: int, x: float, depth: float = 2.0) -> Frame:
    """A camera at (x, 0, 0) looking down +z at a wall ``depth`` away."""
    pose = torch.eye(4)
    pose[0, 3] = x
    return Frame(index, torch.full((24, 32, 3), 0.5), torch.full((24, 32), depth), CAMERA, pose)


def _system() -> MuteSLAM:
    system = MuteSLAM(renderer=TSDFRenderer())
    system._default_allocation = SubmapAllocation(threshold=0.25, expand=1.0, samples=500)
    return system


def test_first_frame_creates_a_box_around_its_points_and_camera():
    system = _system()
    frame = _wall_frame(0, 0.0)
    system.trajectory.record(frame, frame.pose)
    assert system.allocation.allocate(None, system, frame)
    lo, hi = system.multimap.submaps[0].bound
    # Points span x,y = +-depth*half-width/f on the wall at z = 2; camera at the origin; expanded by 1 m.
    assert torch.allclose(lo, torch.tensor([-2.0 * 15.5 / 30 - 1, -2.0 * 11.5 / 30 - 1, -1.0]), atol=1e-4)
    assert torch.allclose(hi, torch.tensor([2.0 * 15.5 / 30 + 1, 2.0 * 11.5 / 30 + 1, 3.0]), atol=1e-4)


def test_new_submap_only_when_enough_points_are_outside():
    system = _system()
    for index, x in enumerate([0.0, 0.5, 4.0]):
        frame = _wall_frame(index, x)
        system.trajectory.record(frame, frame.pose)
        created = system.allocation.allocate(None, system, frame)
        assert created == (index != 1), index
    assert len(system.multimap) == 2
    lo, hi = system.multimap.submaps[1].bound
    # Box of the outside points and the camera (x = 4), expanded by 1 m.
    assert abs(float(hi[0]) - (4.0 + 2.0 * 15.5 / 30 + 1.0)) < 1e-5 and abs(float(lo[2]) + 1.0) < 1e-6
    names = [group["name"] for group in system.map_optimizer.param_groups]
    assert names == ["decoders", "submap0", "submap1"]


def test_keyframes_every_k_and_on_submap_creation():
    system = _system()
    keyframing = Keyframing(every=5, pixels=100)
    added = [keyframing.update(None, system, _wall_frame(i, 0.0), created_submap=(i == 7)) for i in range(11)]
    assert [i for i, a in enumerate(added) if a] == [0, 5, 7, 10]
    assert system.keyframes.keyframes[0].uv.shape == (100, 2)
