"""Hash-grid encoders: backend parity (values and gradients), finite differences, fitting, collisions."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import torch

from mute_slam.components import GridHashEncoder, TriPlaneHashEncoder
from mute_slam.encoding import cpp_kernel

BOX = torch.tensor([[-1.0, -0.5, 0.0], [1.0, 1.5, 1.5]])  # V = 6 m^3


def _points(n: int, seed: int = 0, margin: float = 1e-3) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    u = margin + (1 - 2 * margin) * torch.rand(n, 3, generator=g)
    return BOX[0] + u * (BOX[1] - BOX[0])


def _values_and_grads(encoder, x):
    x = x.clone().requires_grad_()
    out = encoder(x)
    weight = torch.randn(out.shape, generator=torch.Generator().manual_seed(1))
    grad_table, grad_x = torch.autograd.grad((out * weight).sum(), [encoder.table, x])
    return out, grad_table, grad_x


def _encoder_pair(cls, backend, **kwargs):
    torch.manual_seed(3)
    ref = cls(BOX, backend="reference", init_scale=0.5, **kwargs)
    other = cls(BOX, backend=backend, init_scale=0.5, **kwargs)
    other.load_state_dict(ref.state_dict())
    return ref, other


@pytest.mark.parametrize("backend", ["torch", "cpp"])
@pytest.mark.parametrize(
    "cls, kwargs",
    [
        (TriPlaneHashEncoder, {}),  # paper sizing: every level dense
        (TriPlaneHashEncoder, {"resolution_factor": 100.0, "power_of_two_table": True}),  # finest levels hashed
        (GridHashEncoder, {}),  # 3-D: most levels hashed
    ],
)
def test_fast_paths_match_reference(backend, cls, kwargs):
    if backend == "cpp" and not cpp_kernel.available():
        pytest.skip(f"compiled kernel unavailable here: {cpp_kernel.failure()}")
    ref, fast = _encoder_pair(cls, backend, **kwargs)
    x = _points(3000)
    for expected, actual in zip(_values_and_grads(ref, x), _values_and_grads(fast, x)):
        scale = float(expected.detach().abs().max())
        assert torch.allclose(actual, expected, atol=2e-6 * scale, rtol=1e-4), float((actual - expected).abs().max()) / scale


def test_points_outside_the_box_get_zero_features_and_no_gradient():
    for backend in ["reference", "torch"] + (["cpp"] if cpp_kernel.available() else []):
        enc = TriPlaneHashEncoder(BOX, backend=backend, init_scale=0.5)
        x = torch.tensor([[5.0, 0.0, 0.5], [0.0, 0.5, 0.7]], requires_grad=True)
        out = enc(x)
        assert torch.all(out[0] == 0) and torch.any(out[1] != 0)
        (grad,) = torch.autograd.grad(out.sum(), [x])
        assert torch.all(grad[0] == 0)


@pytest.mark.parametrize("cls", [TriPlaneHashEncoder, GridHashEncoder])
def test_reference_gradients_match_finite_differences(cls):
    enc = cls(BOX, backend="reference", init_scale=0.5, n_levels=3, base_resolution=4,
              resolution_factor=4.0).double()
    x = _points(6, seed=2).double().requires_grad_()

    def f(table, points):
        return torch.func.functional_call(enc, {"table": table}, (points,))

    assert torch.autograd.gradcheck(f, (enc.table.detach().clone().requires_grad_(), x), eps=1e-6, atol=1e-5)


def test_encoder_fits_an_analytic_field():
    """Tri-plane features + a linear read-out reproduce a smooth 3-D field to a few percent of its range."""
    torch.manual_seed(0)
    box = torch.tensor([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    enc = TriPlaneHashEncoder(box, init_scale=1e-4)
    head = torch.nn.Sequential(torch.nn.Linear(enc.out_dim, 32), torch.nn.ReLU(), torch.nn.Linear(32, 1))

    def field(p):
        return torch.sin(2 * torch.pi * p[:, 0]) * torch.cos(2 * torch.pi * p[:, 1]) + p[:, 2] ** 2

    opt = torch.optim.Adam([*enc.parameters(), *head.parameters()], lr=1e-2)
    for _ in range(1500):
        p = torch.rand(2048, 3)
        loss = ((head(enc(p)).squeeze(1) - field(p)) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    test = torch.rand(5000, 3, generator=torch.Generator().manual_seed(9))
    with torch.no_grad():
        rmse = ((head(enc(test)).squeeze(1) - field(test)) ** 2).mean().sqrt()
    assert rmse < 0.03, f"held-out RMSE {rmse:.4f} (field range 3)"


def test_triplane_collides_less_than_a_3d_grid_of_equal_table_size():
    box = torch.tensor([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]])
    tri = TriPlaneHashEncoder(box, resolution_factor=100.0, power_of_two_table=True, backend="reference")
    grid = GridHashEncoder(box, resolution_factor=100.0, power_of_two_table=True, table_factor=1, backend="reference")
    assert tri.max_rows == grid.max_rows
    x = box[1] * torch.rand(20000, 3, generator=torch.Generator().manual_seed(5))
    tri_collisions, grid_collisions = tri.count_collisions(x), grid.count_collisions(x)
    assert 0 < tri_collisions < grid_collisions / 5, (tri_collisions, grid_collisions)
    assert TriPlaneHashEncoder(box, backend="reference").count_collisions(x) == 0  # paper sizing: dense


def test_unknown_backend_is_rejected():
    enc = TriPlaneHashEncoder(BOX, backend="gpu-magic")
    with pytest.raises(ValueError, match="unknown encoder backend 'gpu-magic'"):
        enc(_points(4))


def test_missing_compiler_falls_back_with_one_warning():
    code = (
        "import warnings, torch\n"
        "from mute_slam.components import TriPlaneHashEncoder\n"
        "box = torch.tensor([[0., 0, 0], [1, 1, 1]])\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    enc = TriPlaneHashEncoder(box, init_scale=0.5)\n"
        "    x = torch.rand(100, 3)\n"
        "    a = enc(x); b = enc(x)\n"
        "ref = TriPlaneHashEncoder(box, backend='reference'); ref.load_state_dict(enc.state_dict())\n"
        "msgs = [str(w.message) for w in caught if 'kernel unavailable' in str(w.message)]\n"
        "print(len(msgs), float((a - ref(x)).abs().max()))\n"
    )
    env = dict(os.environ, MUTE_SLAM_NO_CPP="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True).stdout
    count, error = out.split()
    assert count == "1" and float(error) < 1e-6


@pytest.mark.parametrize("cls", [TriPlaneHashEncoder, GridHashEncoder])
def test_tsdf_and_colour_tables_in_one_pass_equal_two_separate_lookups(cls):
    # A sub-map's two encoders read the same corners; the compiled kernel serves both in one pass.
    if not cpp_kernel.available():
        pytest.skip(f"compiled kernel unavailable: {cpp_kernel.failure()}")
    from mute_slam.map.submap import SubMap

    torch.manual_seed(5)
    submap = SubMap(BOX, lambda box: cls(box, backend="cpp", init_scale=0.5))
    assert submap.tsdf_encoder.shares_lookup_with(submap.color_encoder)
    x = torch.cat([_points(3000, seed=2), BOX[1][None] + 0.1])  # the last point is outside the box
    weights = [torch.randn(3001, submap.tsdf_encoder.out_dim, generator=torch.Generator().manual_seed(s))
               for s in (7, 8)]

    def run(encode):
        points = x.clone().requires_grad_()
        tsdf, color = encode(points)
        loss = (tsdf * weights[0]).sum() + (color * weights[1]).sum()
        grads = torch.autograd.grad(loss, [submap.tsdf_encoder.table, submap.color_encoder.table, points])
        return (tsdf, color, *grads)

    together = run(submap.encode)
    apart = run(lambda p: (submap.tsdf_encoder(p), submap.color_encoder(p)))
    assert torch.equal(together[0], apart[0]) and torch.equal(together[1], apart[1])  # same sums, same order
    assert torch.equal(together[2], apart[2]) and torch.equal(together[3], apart[3])
    scale = float(apart[4].abs().max())
    assert torch.allclose(together[4], apart[4], rtol=1e-4, atol=1e-5 * scale)  # point gradient: one sum of both
    assert float(together[0][-1].abs().sum()) == 0.0


@pytest.mark.parametrize("cls", [TriPlaneHashEncoder, GridHashEncoder])
def test_table_and_point_gradients_in_one_pass_equal_the_separate_passes(cls):
    # Mapping with poses needs both gradients; the compiled kernel computes them in one pass over the corners,
    # tracking (point gradient only) and a fixed-pose map update (tables only) in their own passes.
    if not cpp_kernel.available():
        pytest.skip(f"compiled kernel unavailable: {cpp_kernel.failure()}")
    torch.manual_seed(6)
    encoder = cls(BOX, backend="cpp", init_scale=0.5)
    x = torch.cat([_points(5000, seed=3), BOX[1][None] + 0.1, BOX[0][None] - 0.2])  # two points outside
    weight = torch.randn(x.shape[0], encoder.out_dim, generator=torch.Generator().manual_seed(9))

    def grads(table: bool, points: bool):
        encoder.table.requires_grad_(table)
        p = x.clone().requires_grad_(points)
        wanted = [t for t, want in ((encoder.table, table), (p, points)) if want]
        try:
            return torch.autograd.grad((encoder(p) * weight).sum(), wanted)
        finally:
            encoder.table.requires_grad_(True)

    table_grad, point_grad = grads(True, True)
    (table_alone,), (points_alone,) = grads(True, False), grads(False, True)
    assert torch.equal(table_grad, table_alone)  # the same scatter, in the same order
    scale = float(points_alone.abs().max())
    assert torch.allclose(point_grad, points_alone, rtol=1e-5, atol=1e-6 * scale)  # the same terms, summed in blocks
    assert float(point_grad[-2:].abs().sum()) == 0.0 and float(table_grad.abs().sum()) > 0
    threads = torch.get_num_threads()
    try:
        torch.set_num_threads(1 if threads > 1 else 2)
        other = grads(True, True)
    finally:
        torch.set_num_threads(threads)
    assert torch.equal(other[0], table_grad) and torch.equal(other[1], point_grad)  # independent of the thread count


@pytest.mark.parametrize("cls", [TriPlaneHashEncoder, GridHashEncoder])
@pytest.mark.parametrize("with_points", [False, True])
def test_row_sparse_table_gradients_equal_the_dense_ones(cls, with_points):
    # mapping.sparse_tables: the kernel lists only the touched rows, in order, with the dense gradient's sums;
    # the point gradient (mapping with poses takes the fused pass) is unchanged.
    if not cpp_kernel.available():
        pytest.skip(f"compiled kernel unavailable: {cpp_kernel.failure()}")
    from mute_slam.map.submap import SubMap

    torch.manual_seed(7)
    submap = SubMap(BOX, lambda box: cls(box, backend="cpp", init_scale=0.5))
    x = torch.cat([_points(2000, seed=4), BOX[1][None] + 0.1])  # the last point is outside the box
    weights = [torch.randn(2001, submap.tsdf_encoder.out_dim, generator=torch.Generator().manual_seed(s))
               for s in (1, 2)]
    tables = [submap.tsdf_encoder.table, submap.color_encoder.table]

    def grads(sparse: bool):
        submap.tsdf_encoder.sparse_grad = submap.color_encoder.sparse_grad = sparse
        points = x.clone().requires_grad_(with_points)
        tsdf, color = submap.encode(points)
        loss = (tsdf * weights[0]).sum() + (color * weights[1]).sum()
        return torch.autograd.grad(loss, tables + ([points] if with_points else []))

    dense, sparse, again = grads(False), grads(True), grads(True)
    for d, s, a in zip(dense[:2], sparse[:2], again[:2]):
        assert s.is_sparse and not d.is_sparse
        assert torch.equal(s.to_dense(), d)  # the same sums in the same order
        rows = s._indices()[0] * d.shape[1] + s._indices()[1]
        assert bool((rows[1:] > rows[:-1]).all())  # each row once, ascending
        assert s._nnz() == int((d != 0).any(-1).sum()) < d.shape[0] * d.shape[1]  # the touched rows, not all
        assert torch.equal(a.to_dense(), d)  # the scratch gradient was left all zero
    if with_points:
        assert torch.equal(sparse[2], dense[2])
