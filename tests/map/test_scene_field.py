"""The scene as the renderer's field: TSDF-only and colour-only queries against the one-pass query."""

from __future__ import annotations

import torch

from mute_slam.system import MuteSLAM


def _render(color_min_weight: float, loss: str):
    torch.manual_seed(0)
    scene = MuteSLAM().scene
    scene.renderer.color_min_weight = color_min_weight
    submap = scene.multimap.add_submap(torch.tensor([[-1.0, -1.0, 0.0], [1.0, 1.0, 3.0]]))
    g = torch.Generator().manual_seed(1)
    directions = torch.cat([torch.rand(300, 2, generator=g) * 0.6 - 0.3, torch.ones(300, 1)], dim=1)
    out = scene.render(torch.zeros(300, 3), directions, torch.full((300,), 1.5))
    getattr(out, loss).sum().backward()
    return out, submap.tsdf_encoder.table.grad, submap.color_encoder.table.grad


def test_colour_where_weighted_keeps_depth_and_its_gradient_and_bounds_the_colour():
    whole, tsdf_grad, _ = _render(0.0, "depth")
    sparse, sparse_tsdf_grad, _ = _render(1e-4, "depth")
    assert torch.equal(whole.weights, sparse.weights) and torch.equal(whole.depth, sparse.depth)
    assert torch.equal(tsdf_grad, sparse_tsdf_grad)  # depth never reads colour
    whole, _, color_grad = _render(0.0, "rgb")
    sparse, _, sparse_color_grad = _render(1e-4, "rgb")
    dropped = (whole.weights * (whole.weights < 1e-4)).sum(1).detach()
    assert bool(((whole.rgb - sparse.rgb).abs().max(1).values <= dropped + 1e-6).all())
    assert torch.allclose(color_grad, sparse_color_grad, atol=1e-3 * float(color_grad.abs().max()))
    assert int((sparse_color_grad != 0).sum()) < int((color_grad != 0).sum())  # fewer rows touched
    # What it gives up: the colour loss's pull on the TSDF through the left-out samples' weights (a left-out
    # sample in front of a surface would hide it behind its own colour), which is why it is off by default.
