"""Sub-map routing ("oldest map wins"), out-of-map reporting and growth at run time."""

from __future__ import annotations

import functools

import torch

from mute_slam.components import TriPlaneHashEncoder
from mute_slam.map import MultiMap

FACTORY = functools.partial(TriPlaneHashEncoder, backend="reference", init_scale=0.5, n_levels=4)


def _three_maps() -> MultiMap:
    multi = MultiMap(FACTORY)
    multi.add_submap(torch.tensor([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]]))  # 0
    multi.add_submap(torch.tensor([[1.0, 0.0, 0.0], [3.0, 2.0, 2.0]]))  # 1 overlaps 0 on x in [1, 2]
    multi.add_submap(torch.tensor([[1.5, 0.0, 0.0], [4.0, 2.0, 2.0]]))  # 2 overlaps 0 and 1
    return multi


def test_oldest_containing_submap_wins():
    multi = _three_maps()
    x = torch.tensor(
        [
            [1.7, 1.0, 1.0],  # in 0, 1 and 2 -> 0 (the reference code would pick 2)
            [2.5, 1.0, 1.0],  # in 1 and 2 -> 1
            [3.5, 1.0, 1.0],  # only 2
            [0.5, 1.0, 1.0],  # only 0
            [9.0, 1.0, 1.0],  # outside all
        ]
    )
    assert multi.route(x).tolist() == [0, 1, 2, 0, -1]
    assert multi.observed(x) == [0, 1, 2]


def test_points_use_only_their_owner_encoders():
    multi = _three_maps()
    x = torch.tensor([[1.7, 1.0, 1.0], [2.5, 1.2, 0.3], [9.0, 1.0, 1.0]])
    tsdf, color, owner = multi.encode(x)
    assert torch.allclose(tsdf[0], multi.submaps[0].tsdf_encoder(x[:1])[0])
    assert torch.allclose(color[1], multi.submaps[1].color_encoder(x[1:2])[0])
    assert torch.all(tsdf[2] == 0) and torch.all(color[2] == 0) and owner[2] == -1
    # A shared point's gradient reaches the oldest map only.
    tsdf.sum().backward()
    assert multi.submaps[0].tsdf_encoder.table.grad.abs().sum() > 0
    assert multi.submaps[2].tsdf_encoder.table.grad is None


def test_one_table_alone_equals_its_part_of_the_shared_pass():
    multi = MultiMap(functools.partial(TriPlaneHashEncoder, init_scale=0.5, n_levels=4))  # the default backend
    multi.add_submap(torch.tensor([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]]))
    multi.add_submap(torch.tensor([[1.0, 0.0, 0.0], [3.0, 2.0, 2.0]]))
    x = torch.rand(500, 3) * torch.tensor([3.5, 2.0, 2.0])
    tsdf, color, owner = multi.encode(x)
    tsdf_alone, tsdf_owner = multi.encode(x, ("tsdf",))
    color_alone, _ = multi.encode(x, ("color",))
    assert torch.equal(tsdf, tsdf_alone) and torch.equal(color, color_alone) and torch.equal(owner, tsdf_owner)
    assert set(owner.tolist()) == {-1, 0, 1}


def test_submaps_are_added_at_run_time_with_their_own_tables():
    multi = MultiMap(FACTORY)
    small = multi.add_submap(torch.tensor([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]))
    big = multi.add_submap(torch.tensor([[0.0, 0.0, 0.0], [4.0, 4.0, 4.0]]))
    assert len(multi) == 2 and big.volume == 64.0
    assert big.tsdf_encoder.finest == 200 and small.tsdf_encoder.finest == 50
    assert small.tsdf_encoder.table is not small.color_encoder.table
    names = {name for name, _ in multi.named_parameters()}
    assert "submaps.1.color_encoder.table" in names
