"""LazyAdam: dense Adam where gradients are dense or every row is touched; only the touched rows otherwise."""

from __future__ import annotations

import io

import pytest
import torch

from mute_slam.components import TriPlaneHashEncoder
from mute_slam.encoding import cpp_kernel
from mute_slam.map import lazy_adam
from mute_slam.map.lazy_adam import LazyAdam
from mute_slam.runtime import make_adam

BOX = torch.tensor([[0.0, 0.0, 0.0], [2.0, 1.5, 1.0]])

needs_kernel = pytest.mark.skipif(not cpp_kernel.available(), reason="compiled hash-grid kernel unavailable")


def _points(seed: int, n: int = 1500) -> torch.Tensor:
    return torch.rand(n, 3, generator=torch.Generator().manual_seed(seed)) * BOX[1]


def _loss(encoder, x: torch.Tensor) -> torch.Tensor:
    """Linear in the table, so a batch's gradient does not depend on earlier steps: the optimisers compared see the
    same gradients, and float rounding cannot feed back through the loss (Adam's step is about lr * sign(g) for
    any g, so rounding on a row with |g| near eps would grow step by step)."""
    weight = torch.randn(len(x), encoder.out_dim, generator=torch.Generator().manual_seed(0))
    return (encoder(x) * weight).sum()


def _fit(sparse: bool, batches: list[torch.Tensor], adam=LazyAdam, lookups: int = 1):
    """A table after Adam steps on :func:`_loss` at each batch of points."""
    torch.manual_seed(0)
    encoder = TriPlaneHashEncoder(BOX, n_levels=6, backend="cpp", init_scale=0.1)
    encoder.sparse_grad = sparse
    optimizer = make_adam([encoder.table], adam, lr=1e-2)
    for x in batches:
        optimizer.zero_grad(set_to_none=True)
        loss = sum(_loss(encoder, x) for _ in range(lookups))
        loss.backward()
        assert encoder.table.grad.is_sparse == sparse
        optimizer.step()
    return encoder.table.detach().clone(), optimizer


@needs_kernel
@pytest.mark.parametrize("lookups", [1, 2])  # 2: autograd sums two sparse gradients (duplicate rows)
def test_rows_every_step_touches_get_dense_adams_update(lookups):
    batches = [_points(1)] * 6
    dense, _ = _fit(False, batches, torch.optim.Adam, lookups)
    lazy, _ = _fit(True, batches, LazyAdam, lookups)
    start, _ = _fit(False, [], torch.optim.Adam)
    moved = (dense != start).any(-1)
    assert 0 < int(moved.sum()) < moved.numel()  # some rows untouched: they stay put in both
    assert torch.equal(lazy[~moved], start[~moved])
    assert torch.allclose(lazy, dense, rtol=0, atol=1e-6)  # float32 rounding of the same formula (steps of 1e-2)


@needs_kernel
def test_rows_a_step_does_not_touch_keep_their_value():
    a, b = _points(2), _points(3)
    batches = [a, b, b, b]
    lazy, _ = _fit(True, batches)
    dense, _ = _fit(False, batches, torch.optim.Adam)
    after_a, _ = _fit(True, batches[:1])
    _, opt = _fit(True, batches[:2])
    # Rows only the first batch touched: lazy Adam leaves them as the first step left them; dense Adam moves them
    # on with their momentum.
    only_a = (_grad_rows(a) & ~_grad_rows(b))
    assert int(only_a.sum()) > 0
    assert torch.equal(lazy[only_a], after_a[only_a])
    assert float((dense[only_a] - after_a[only_a]).abs().max()) > 1e-3
    assert float(opt.state[opt.param_groups[0]["params"][0]]["step"]) == 2


def _grad_rows(x: torch.Tensor) -> torch.Tensor:
    torch.manual_seed(0)
    encoder = TriPlaneHashEncoder(BOX, n_levels=6, backend="cpp", init_scale=0.1)
    (grad,) = torch.autograd.grad(_loss(encoder, x), [encoder.table])
    return (grad != 0).any(-1)


@needs_kernel
def test_compiled_row_step_equals_the_pytorch_step(monkeypatch):
    batches = [_points(4), _points(5), _points(4)]
    compiled, _ = _fit(True, batches)
    monkeypatch.setattr(lazy_adam, "load_kernel", lambda: None)
    fallback, _ = _fit(True, batches)
    assert torch.allclose(compiled, fallback, rtol=0, atol=1e-6)


def test_dense_gradients_take_adams_own_step():
    def run(adam):
        torch.manual_seed(0)
        net = torch.nn.Sequential(torch.nn.Linear(3, 8), torch.nn.ReLU(), torch.nn.Linear(8, 1))
        optimizer = make_adam(net.parameters(), adam, lr=1e-2)
        for seed in range(4):
            optimizer.zero_grad()
            net(_points(seed, 64)).square().sum().backward()
            optimizer.step()
        return [p.detach() for p in net.parameters()]

    for lazy, adam in zip(run(LazyAdam), run(torch.optim.Adam)):
        assert torch.equal(lazy, adam)


@needs_kernel
def test_resuming_from_a_state_dict_continues_the_same_steps():
    batches = [_points(6), _points(7), _points(6), _points(7)]
    straight, _ = _fit(True, batches)
    table, optimizer = _fit(True, batches[:2])
    buffer = io.BytesIO()
    torch.save(optimizer.state_dict(), buffer)
    encoder = TriPlaneHashEncoder(BOX, n_levels=6, backend="cpp", init_scale=0.1)
    encoder.sparse_grad = True
    with torch.no_grad():
        encoder.table.copy_(table)
    resumed = make_adam([encoder.table], LazyAdam, lr=1e-2)
    resumed.load_state_dict(torch.load(io.BytesIO(buffer.getvalue())))
    for x in batches[2:]:
        resumed.zero_grad(set_to_none=True)
        _loss(encoder, x).backward()
        resumed.step()
    assert torch.equal(encoder.table.detach(), straight)


@needs_kernel
def test_mapping_sparse_tables_steps_only_the_rendered_rows():
    # The system's switch reaches the sub-maps' encoders and the map optimiser: one map step on rays through a
    # corner of the box moves the decoders and the tables' touched rows, and no other row.
    from mute_slam.loops.config import MappingConfig
    from mute_slam.system import MuteSLAM

    system = MuteSLAM(mapping=MappingConfig(sparse_tables=True))
    scene, optimiser = system.scene, system.map_optimiser
    scene.multimap.add_submap(torch.tensor([[-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]]))
    optimiser.add_submap(0)
    tables = [scene.multimap.submaps[0].tsdf_encoder.table, scene.multimap.submaps[0].color_encoder.table]
    before = [t.detach().clone() for t in tables]
    decoder_before = [p.detach().clone() for p in scene.decoder_parameters()]
    g = torch.Generator().manual_seed(0)
    directions = torch.nn.functional.normalize(torch.rand(64, 3, generator=g) * 0.2 + torch.tensor([0.0, 0.0, 1.0]), dim=1)
    output = scene.render(torch.zeros(64, 3), directions, torch.full((64,), 1.0))
    optimiser.zero_grad()
    optimiser.backward((output.depth - 1.0).square().sum() + output.rgb.square().sum())
    assert all(t.grad.is_sparse for t in tables)
    optimiser.step()
    for table, old in zip(tables, before):
        moved = (table.detach() != old).any(-1)
        touched = torch.zeros_like(moved)
        touched[tuple(table.grad.coalesce()._indices())] = True
        assert 0 < int(moved.sum()) and bool((moved <= touched).all())
    assert any(not torch.equal(p, old) for p, old in zip(scene.decoder_parameters(), decoder_before))
