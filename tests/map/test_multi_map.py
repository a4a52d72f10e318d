"""Sub-map routing ("oldest map wins"), out-of-map reporting and growth at run time."""

from __future__ import annotations

import functools

import pytest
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


def test_compiled_route_gives_the_owners_of_the_comparisons(monkeypatch):
    """The kernel's one pass over all boxes against PyTorch's comparisons box by box: overlapping boxes, a moved
    sub-map, points exactly on faces and corners (closed boxes), NaN and infinite coordinates (outside)."""
    from mute_slam.encoding import cpp_kernel
    from mute_slam.map import multi_map

    if not cpp_kernel.available():
        pytest.skip(f"compiled kernel unavailable: {cpp_kernel.failure()}")
    multi = _three_maps()
    multi.add_submap(torch.tensor([[3.5, 0.5, 0.5], [5.0, 1.5, 1.5]]))
    turn = torch.eye(4)
    turn[:3, :3] = torch.linalg.matrix_exp(torch.tensor([[0.0, -0.3, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    turn[:3, 3] = torch.tensor([0.2, -0.1, 0.05])
    multi.submaps[1].move(turn)
    generator = torch.Generator().manual_seed(0)
    corners = torch.cat([s.bound for s in multi.submaps])  # on faces of the unmoved boxes (and near the moved one's)
    x = torch.cat([torch.rand(5000, 3, generator=generator) * torch.tensor([6.0, 2.4, 2.4]) - 0.2, corners,
                   multi.submaps[1].corners(), torch.tensor([[float("nan"), 1.0, 1.0], [1.0, float("inf"), 1.0]])])
    x[:200, 0], x[:200, 1:] = 2.0, x[:200, 1:].clamp(0.0, 2.0)  # on box 0's face x = 2
    compiled = multi.route(x)
    monkeypatch.setattr(multi_map.cpp_kernel, "available", lambda: False)
    compared = multi.route(x)
    assert torch.equal(compiled, compared)
    assert set(compared.tolist()) == {-1, 0, 1, 2, 3}
    assert (compared[:200] >= 0).all()  # a face belongs to the box
    assert compared[-2:].tolist() == [-1, -1]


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


@pytest.mark.parametrize("one_pass", [True, False], ids=["one_pass", "sorted_runs"])
@pytest.mark.parametrize("needs", ["both", "points", "tables"])
def test_a_batch_over_several_submaps_equals_encoding_each_owner_alone(one_pass, needs, monkeypatch):
    """Features and gradients (tables and points: mapping with poses, tracking, mapping without) of a mixed batch,
    bit for bit against each sub-map encoding its own points on its own, in their original order (the compiled
    kernel: its sums follow the point order), one sub-map moved by loop closure and one owning no point (no table
    gradient, so Adam leaves it alone)."""
    monkeypatch.setattr(MultiMap, "one_pass", one_pass)
    multi = MultiMap(functools.partial(TriPlaneHashEncoder, init_scale=0.5, n_levels=4))
    for low in (0.0, 1.0, 1.5, 9.0):
        multi.add_submap(torch.tensor([[low, 0.0, 0.0], [low + 2.0, 2.0, 2.0]]))
    turn = torch.eye(4)
    turn[:3, :3] = torch.linalg.matrix_exp(torch.tensor([[0.0, -0.05, 0.0], [0.05, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    turn[:3, 3] = torch.tensor([0.02, -0.01, 0.0])
    multi.submaps[1].move(turn)
    x = (torch.rand(3000, 3, generator=torch.Generator().manual_seed(0)) * torch.tensor([4.5, 2.0, 2.0]))
    owner = multi.route(x)
    assert set(owner.tolist()) == {-1, 0, 1, 2}
    weights = torch.randn(3000, multi.feature_dim, generator=torch.Generator().manual_seed(1))

    def grads(encode):
        multi.zero_grad(set_to_none=True)
        multi.requires_grad_(needs != "points")
        points = x.clone().requires_grad_(needs != "tables")
        tsdf, color = encode(points)
        ((tsdf * weights).sum() + (color * weights).square().sum()).backward()
        return [tsdf.detach(), color.detach(), points.grad] + [p.grad for p in multi.parameters()]

    def each_alone(points):
        tsdf, color = (points.new_zeros(points.shape[0], multi.feature_dim) for _ in range(2))
        for k, submap in enumerate(multi.submaps):
            index = (owner == k).nonzero().squeeze(1)
            if len(index):
                t, c = submap.encode(points[index], ("tsdf", "color"))
                tsdf, color = tsdf.index_put((index,), t), color.index_put((index,), c)
        return tsdf, color

    batch, alone = grads(lambda points: multi.encode(points)[:2]), grads(each_alone)
    for a, b in zip(batch, alone):
        assert (a is None and b is None) or torch.equal(a, b)
    tables = batch[3:]
    assert all(g is None for g in tables[6:]) and all((g is None) == (needs == "points") for g in tables[:6])
    assert (batch[2] is None) == (needs == "tables")
    assert torch.all(batch[0][owner == -1] == 0)
    if batch[2] is not None:
        assert batch[2][owner == -1].abs().sum() == 0
    # One pass over a batch wholly outside every sub-map: zero features and a zero point gradient of its shape (the
    # sorted path returns constant zeros there).
    if one_pass and needs != "tables":
        outside = torch.full((7, 3), 20.0, requires_grad=True)
        tsdf, color, _ = multi.encode(outside)
        (tsdf.sum() + color.sum()).backward()
        assert torch.all(tsdf == 0) and torch.equal(outside.grad, torch.zeros(7, 3))


def test_sparse_grad_reaches_every_submaps_encoders():
    # mapping.sparse_tables sets the multi-map's flag before any sub-map exists; sub-maps added later (at run time,
    # or from a checkpoint) take it too.
    multi = MultiMap(FACTORY, sparse_grad=True)
    multi.add_submap(torch.tensor([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]]))
    multi.add_submap(torch.tensor([[1.0, 0.0, 0.0], [3.0, 2.0, 2.0]]))
    assert all(s.tsdf_encoder.sparse_grad and s.color_encoder.sparse_grad for s in multi.submaps)
    assert not MultiMap(FACTORY).sparse_grad
