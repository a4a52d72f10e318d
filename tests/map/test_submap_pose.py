"""A sub-map's pose: moving it moves the surfaces it encodes, rigidly; checkpoints keep it; old ones load."""

from __future__ import annotations

import torch
from scipy.spatial.transform import Rotation

from mute_slam.components import TriPlaneHashEncoder
from mute_slam.map.multi_map import MultiMap
from mute_slam.map.submap import SubMap

BOUND = torch.tensor([[0.0, 0.0, 0.0], [2.0, 1.0, 1.5]])


def _encoder(bound):
    return TriPlaneHashEncoder(bound, n_levels=4, base_resolution=4, features_per_level=2, resolution_factor=4.0)


def _correction() -> torch.Tensor:
    pose = torch.eye(4)
    pose[:3, :3] = torch.from_numpy(Rotation.from_rotvec([0.1, -0.3, 0.2]).as_matrix()).float()
    pose[:3, 3] = torch.tensor([0.4, -0.2, 0.1])
    return pose


def test_a_moved_submap_encodes_the_moved_points_as_the_old_ones():
    torch.manual_seed(0)
    submap = SubMap(BOUND, _encoder, anchor=5)
    with torch.no_grad():
        for p in submap.parameters():
            p.normal_()
    x = torch.rand(500, 3) * (BOUND[1] - BOUND[0]) + BOUND[0]
    before = submap.encode(x)
    correction = _correction()
    submap.move(correction)
    moved = x @ correction[:3, :3].T + correction[:3, 3]
    after = submap.encode(moved)
    for a, b in zip(before, after):
        torch.testing.assert_close(a, b, atol=1e-4, rtol=1e-4)
    assert bool(submap.contains(moved).all())
    corners = submap.corners()
    torch.testing.assert_close(corners.mean(0), correction[:3, :3] @ BOUND.mean(0) + correction[:3, 3])


def test_routing_follows_the_moved_box():
    multi = MultiMap(_encoder)
    multi.add_submap(BOUND, anchor=0)
    point = torch.tensor([[1.9, 0.5, 0.5]])  # inside, near the +x face
    assert multi.route(point).tolist() == [0]
    shift = torch.eye(4)
    shift[0, 3] = 0.5
    multi.submaps[0].move(shift)
    assert multi.route(point).tolist() == [0]
    assert multi.route(point - torch.tensor([1.8, 0, 0])).tolist() == [-1]  # x = 0.1, now outside


def test_the_pose_survives_a_state_dict_and_old_state_dicts_load_unmoved():
    submap = SubMap(BOUND, _encoder, anchor=7)
    submap.move(_correction())
    copy = SubMap(BOUND, _encoder)
    copy.load_state_dict(submap.state_dict())
    assert copy.moved and int(copy.anchor) == 7
    torch.testing.assert_close(copy.pose, submap.pose)
    old = {k: v for k, v in submap.state_dict().items() if k not in ("pose", "anchor")}
    fresh = SubMap(BOUND, _encoder)
    fresh.load_state_dict(old)
    assert not fresh.moved and int(fresh.anchor) == -1
