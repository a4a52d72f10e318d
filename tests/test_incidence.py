"""Surface incidence from a depth image against planes whose normals are known."""

from __future__ import annotations

import pytest
import torch

from mute_slam.incidence import FLOOR, STEP, surface_incidence
from mute_slam.structures import Camera

CAMERA = Camera(64, 48, 50.0, 50.0, 31.5, 23.5)


def _plane(normal: list[float], offset: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Depth image of the plane n . x = offset, every pixel's uv, and |n . r| per pixel."""
    n = torch.nn.functional.normalize(torch.tensor(normal), dim=0)
    rays = CAMERA.pixel_directions()
    depth = offset / (rays @ n)
    v, u = torch.meshgrid(torch.arange(CAMERA.height), torch.arange(CAMERA.width), indexing="ij")
    return depth, torch.stack([u.flatten(), v.flatten()], dim=-1), (rays @ n).abs().flatten()


def test_tilted_plane_gives_the_cosine_with_its_normal_inside_the_border():
    depth, uv, expected = _plane([0.0, -0.6, 0.8], 2.0)
    incidence = surface_incidence(depth, CAMERA, uv)
    inside = ((uv[:, 0] >= STEP) & (uv[:, 0] < CAMERA.width - STEP) & (uv[:, 1] >= STEP)
              & (uv[:, 1] < CAMERA.height - STEP))
    assert torch.allclose(incidence[inside], expected[inside], atol=1e-4)
    assert float(expected[inside].min()) < 0.7  # the plane is far from fronto-parallel
    assert bool((incidence[~inside] == 1).all())  # no full stencil at the border: the depth gap as it is


def test_grazing_views_are_floored_and_edges_and_holes_fall_back_to_the_gap():
    depth, uv, expected = _plane([0.0, 0.995, 0.0999], 0.3)  # a floor seen almost edge-on
    depth = depth.clamp(0.0, 50.0)
    incidence = surface_incidence(depth, CAMERA, uv).reshape(CAMERA.height, CAMERA.width)
    assert float(expected.reshape(CAMERA.height, CAMERA.width)[25, 32]) < FLOOR
    assert float(incidence[25, 32]) == pytest.approx(FLOOR)
    tilted, _, expected = _plane([0.5, -0.6, 0.6], 2.0)
    expected = expected.reshape(CAMERA.height, CAMERA.width)
    tilted[:, 40:] *= 0.8  # a step in depth at column 40
    tilted[10, 10] = 0.0  # a hole
    incidence = surface_incidence(tilted, CAMERA, uv).reshape(CAMERA.height, CAMERA.width)
    assert float(expected[10:21, 12:42].max()) < 0.9  # so the fallback 1 differs from the cosine there
    assert float(incidence[20, 38]) == 1.0 and float(incidence[20, 41]) == 1.0  # across the step
    assert float(incidence[10, 12]) == 1.0  # beside the hole
    assert abs(float(incidence[20, 30] - expected[20, 30])) < 1e-4  # away from both
