"""TSDF volume rendering against analytic scenes and a hand-written second implementation."""

from __future__ import annotations

import math

import pytest
import torch

from mute_slam.components import Field, TSDFRenderer


def _plane_field(depth: float, delta: float):
    """A wall at z = depth facing a camera at the origin: TSDF (depth - z) / delta, clipped."""

    def field(p):
        return ((depth - p[:, 2]) / delta).clamp(-1, 1), torch.full_like(p, 0.25)

    return field


def _sphere_field(centre: torch.Tensor, radius: float, delta: float):
    def field(p):
        sdf = (p - centre).norm(dim=-1) - radius
        return (sdf / delta).clamp(-1, 1), torch.stack([p[:, 0] * 0 + 0.9, p[:, 1] * 0 + 0.1, p[:, 2] * 0 + 0.5], -1)

    return field


def _rays(n: int):
    """Pixel rays of a camera at the origin looking down +z (direction has unit z component)."""
    g = torch.Generator().manual_seed(0)
    xy = (torch.rand(n, 2, generator=g) - 0.5) * 0.4
    directions = torch.cat([xy, torch.ones(n, 1)], dim=1)
    return torch.zeros(n, 3), directions


def test_plane_depth_is_recovered():
    renderer = TSDFRenderer(n_stratified=32, n_surface=16, beta=30.0, perturb=False).eval()
    origins, directions = _rays(64)
    out = renderer(origins, directions, torch.full((64,), 2.0), _plane_field(2.0, 0.06))
    assert torch.allclose(out.depth, torch.full((64,), 2.0), atol=0.01)
    assert torch.allclose(out.rgb, torch.full((64, 3), 0.25), atol=0.01)  # weights sum to ~1 at a wall
    assert bool((out.weights.sum(1) <= 1 + 1e-6).all())


def test_sphere_depth_is_recovered():
    centre, radius = torch.tensor([0.1, -0.05, 2.0]), 0.5
    origins, directions = _rays(32)
    directions[:, :2] *= 0.4  # keep every ray on the sphere
    # Analytic first hit along p = z * d: |z d - c|^2 = r^2, smaller root.
    a = (directions**2).sum(1)
    b = -2 * (directions * centre).sum(1)
    c = (centre**2).sum() - radius**2
    hit = (-b - torch.sqrt(b * b - 4 * a * c)) / (2 * a)
    assert bool(torch.isfinite(hit).all())
    renderer = TSDFRenderer(n_stratified=32, n_surface=16, beta=30.0, perturb=False).eval()
    out = renderer(origins, directions, hit, _sphere_field(centre, radius, 0.06))
    assert (out.depth - hit).abs().max() < 0.015


def test_weights_match_a_hand_written_loop_and_sum_to_at_most_one():
    renderer = TSDFRenderer(beta=10.0, perturb=False).eval()
    g = torch.Generator().manual_seed(4)
    tsdf = torch.rand(5, 7, generator=g) * 2 - 1
    rgb = torch.rand(5, 7, 3, generator=g)
    z = torch.sort(torch.rand(5, 7, generator=g) * 3, dim=1).values
    out = renderer.composite(tsdf, rgb, z)
    for r in range(5):
        accumulated = 0.0
        for n in range(7):
            sigma = 10.0 / (1 + math.exp(10.0 * float(tsdf[r, n])))
            expected = math.exp(-accumulated) * (1 - math.exp(-sigma))
            assert abs(float(out.weights[r, n].detach()) - expected) < 1e-6
            accumulated += sigma
    assert bool((out.weights.sum(1) <= 1 + 1e-6).all()) and bool((out.weights >= 0).all())
    assert torch.allclose(out.depth, (out.weights * z).sum(1))


def test_samples_are_sorted_and_cover_the_surface_band():
    renderer = TSDFRenderer(n_stratified=32, n_surface=8, truncation=0.06, far_factor=1.2)
    depth = torch.tensor([0.5, 1.0, 3.0])
    z = renderer.sample_depths(depth)
    assert z.shape == (3, 40)
    assert bool((z[:, 1:] >= z[:, :-1]).all())
    assert bool((z >= 0).all()) and bool((z <= 1.2 * depth[:, None] + 1e-6).all())
    near_surface = ((z - depth[:, None]).abs() <= 0.06).sum(1)
    assert bool((near_surface >= 8).all())


def test_beta_is_learnable_or_fixed():
    assert isinstance(TSDFRenderer().beta, torch.nn.Parameter)
    fixed = TSDFRenderer(learnable_beta=False)
    assert not isinstance(fixed.beta, torch.nn.Parameter) and float(fixed.beta) == 10.0


def test_bad_options_are_rejected():
    with pytest.raises(ValueError, match="truncation"):
        TSDFRenderer(truncation=0.0)
    with pytest.raises(ValueError, match="color_min_weight"):
        TSDFRenderer(color_min_weight=1.0)


class _SphereField(Field):
    """The sphere as a :class:`Field` whose colour is a learnable function of position; it records how many
    points each query gets."""

    def __init__(self, centre: torch.Tensor, radius: float, delta: float) -> None:
        self.centre, self.radius, self.delta = centre, radius, delta
        self.shift = torch.tensor(0.0, requires_grad=True)  # moves the sphere (a TSDF parameter)
        self.tint = torch.tensor([0.8, 0.3, 0.5], requires_grad=True)  # a colour parameter
        self.color_points: list[int] = []

    def tsdf(self, p):
        sdf = (p - self.centre - self.shift).norm(dim=-1) - self.radius
        return (sdf / self.delta).clamp(-1, 1)

    def color(self, p):
        self.color_points.append(p.shape[0])
        return torch.sigmoid(self.tint + p[:, :1])


def test_colour_only_where_weighted_matches_the_whole_render():
    centre = torch.tensor([0.1, -0.05, 2.0])
    origins, directions = _rays(256)
    depth = torch.full((256,), 1.6)
    renders, grads = {}, {}
    for floor in (0.0, 1e-4):
        field = _SphereField(centre, 0.5, 0.06)
        renderer = TSDFRenderer(n_stratified=32, n_surface=8, beta=25.0, color_min_weight=floor)
        torch.manual_seed(0)
        out = renderer(origins, directions, depth, field)
        (out.rgb.square().sum() + out.depth.sum()).backward()
        renders[floor], grads[floor] = (out, field.color_points), (field.shift.grad, field.tint.grad)
    (whole, whole_points), (sparse, sparse_points) = renders[0.0], renders[1e-4]
    samples = whole.weights.numel()
    assert whole_points == [samples] and sparse_points[0] < 0.5 * samples  # colour asked for at few samples
    assert torch.equal(whole.weights, sparse.weights) and torch.equal(whole.depth, sparse.depth)
    # Each left-out sample would have added at most its weight (< 1e-4) times a colour in [0, 1].
    dropped = (whole.weights * (whole.weights < 1e-4)).sum(1).detach()
    assert bool(((whole.rgb - sparse.rgb).abs().max(1).values <= dropped + 1e-6).all())
    assert float(dropped.max()) > 0  # something was left out
    for a, b in zip(grads[0.0], grads[1e-4]):
        assert torch.allclose(a, b, rtol=1e-3, atol=1e-6)


def test_a_plain_callable_field_is_queried_whole():
    calls = []

    def field(p):
        calls.append(p.shape[0])
        return _plane_field(2.0, 0.06)(p)

    out = TSDFRenderer(n_stratified=8, n_surface=4, color_min_weight=1e-4)(*_rays(10), torch.full((10,), 2.0), field)
    assert calls == [10 * 12] and torch.allclose(out.rgb, torch.full((10, 3), 0.25), atol=0.01)
