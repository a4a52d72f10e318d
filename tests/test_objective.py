"""The objective renders colour only when one of its terms reads it (depth-only tracking skips it)."""

from __future__ import annotations

import pytest
import torch

from conftest import use_field

from mute_slam.components import DepthLoss, FreeSpaceLoss, RGBLoss, TSDFLoss, TSDFRenderer
from mute_slam.errors import DataError
from mute_slam.objective import Objective
from mute_slam.system import MuteSLAM


def wall_field(x: torch.Tensor):
    """A wall at z = 2 whose colour varies over it."""
    return ((2.0 - x[:, 2]) / 0.06).clamp(-1, 1), torch.sigmoid(x)


def render_terms(losses, color_min_weight: float):
    """The objective's value, its gradient with respect to the ray origins, and the points colour was asked at."""
    scene = MuteSLAM(renderer=TSDFRenderer(beta=25.0, perturb=False, color_min_weight=color_min_weight)).scene
    use_field(scene, wall_field)
    asked = []
    scene.color = lambda x: asked.append(len(x)) or wall_field(x)[1]
    scene.field = lambda x: asked.append(len(x)) or wall_field(x)
    scene.multimap.add_submap(torch.tensor([[-2.0, -2.0, 0.0], [2.0, 2.0, 3.0]]))
    generator = torch.Generator().manual_seed(0)
    n = 50
    directions = torch.cat([torch.rand(n, 2, generator=generator) * 0.4 - 0.2, torch.ones(n, 1)], dim=1)
    origins = (torch.rand(n, 3, generator=generator) * 0.02).requires_grad_(True)
    rgb, depth = torch.rand(n, 3, generator=generator), 1.98 + 0.04 * torch.rand(n, generator=generator)
    value = Objective(losses)(scene, origins, directions, rgb, depth)
    return value, torch.autograd.grad(value, origins)[0], sum(asked)


def geometric():
    return [DepthLoss(1.0), FreeSpaceLoss(10.0), TSDFLoss(200.0, 50.0)]


def test_without_a_colour_term_colour_is_never_queried_and_nothing_else_changes():
    for color_min_weight in (0.0, 1e-4):  # colour in the TSDF's pass, and colour only where weighted
        value, grad, asked = render_terms(geometric(), color_min_weight)
        reference, reference_grad, reference_asked = render_terms([RGBLoss(0.0), *geometric()], color_min_weight)
        assert asked == 0 and reference_asked > 0
        assert torch.allclose(value, reference, rtol=1e-6)
        assert torch.allclose(grad, reference_grad, rtol=1e-5, atol=1e-8)
        assert grad.abs().sum() > 0


def test_a_colour_term_still_gets_colour():
    value, _, asked = render_terms([RGBLoss(5.0), *geometric()], 0.0)
    without, _, _ = render_terms(geometric(), 0.0)
    assert asked > 0 and value > without  # the colour residual of a random image adds to the loss


def test_a_ray_counts_when_its_surface_lies_in_a_sub_map_whatever_its_far_bound():
    """A wall 5 cm inside a box's face, nothing beyond: its rays' far bounds (1.2 x depth) are outside every
    sub-map, yet the wall must be learned (filtering on the far bound left such walls free space)."""
    torch.manual_seed(0)
    scene = MuteSLAM().scene
    submap = scene.multimap.add_submap(torch.tensor([[-2.0, -2.0, 0.0], [2.0, 2.0, 2.05]]))
    generator = torch.Generator().manual_seed(0)
    directions = torch.cat([torch.rand(40, 2, generator=generator) * 0.2 - 0.1, torch.ones(40, 1)], dim=1)
    directions = directions / directions.norm(dim=1, keepdim=True)
    origins, rgb = torch.zeros(40, 3), torch.rand(40, 3, generator=generator)
    objective = Objective(geometric(), ray_end="surface")
    inside = objective(scene, origins, directions, rgb, torch.full((40,), 2.0))
    assert inside is not None
    inside.backward()
    assert submap.tsdf_encoder.table.grad.abs().sum() > 0
    assert objective(scene, origins, directions, rgb, torch.full((40,), 2.2)) is None  # the surface is outside
    # Tracking filters on the far bound (on 7-Scenes the surface rule tracked worse, 3.36 -> 3.68 cm), as mapping does
    # by default (mapping.ray_end).
    assert Objective(geometric(), ray_end="far")(scene, origins, directions, rgb, torch.full((40,), 2.0)) is None


def test_the_band_rule_keeps_a_ray_whose_whole_tsdf_band_lies_in_a_sub_map():
    """``band``: the depth plus the truncation must lie in a sub-map; the far bound may not (a wall 15 cm inside a
    box's face, nothing beyond), while a wall nearer the face than the truncation is left out."""
    scene = MuteSLAM().scene
    scene.multimap.add_submap(torch.tensor([[-2.0, -2.0, 0.0], [2.0, 2.0, 2.05]]))
    origins, directions, rgb = torch.zeros(8, 3), torch.tensor([[0.0, 0.0, 1.0]]).repeat(8, 1), torch.rand(8, 3)
    band, far = Objective(geometric(), ray_end="band"), Objective(geometric(), ray_end="far")
    assert scene.renderer.truncation == pytest.approx(0.06)
    assert band(scene, origins, directions, rgb, torch.full((8,), 1.9)) is not None
    assert far(scene, origins, directions, rgb, torch.full((8,), 1.9)) is None
    assert band(scene, origins, directions, rgb, torch.full((8,), 2.0)) is None
    with pytest.raises(DataError, match="ray_end must be one of far, band, surface, got 'end'"):
        Objective(geometric(), ray_end="end")
