"""Tracking's robust objective: rays whose depth error is far above the median are left out."""

from __future__ import annotations

import torch

from conftest import use_field

from mute_slam.components import TSDFRenderer
from mute_slam.objective import Objective
from mute_slam.system import MuteSLAM, default_tracking_losses

TRUNCATION = 0.06


def plane_field(x: torch.Tensor):
    tsdf = ((2.0 - x[:, 2]) / TRUNCATION).clamp(-1, 1)  # a wall at z = 2
    return tsdf, torch.full((len(x), 3), 0.5)


def test_rays_far_off_the_median_error_do_not_count():
    scene = MuteSLAM(renderer=TSDFRenderer(beta=25.0, perturb=False)).scene
    use_field(scene, plane_field)
    scene.multimap.add_submap(torch.tensor([[-2.0, -2.0, 0.0], [2.0, 2.0, 3.0]]))
    generator = torch.Generator().manual_seed(0)
    n, bad = 60, 6
    directions = torch.cat([torch.rand(n, 2, generator=generator) * 0.4 - 0.2, torch.ones(n, 1)], dim=1)
    origins = torch.zeros(n, 3)
    rgb = torch.full((n, 3), 0.5)
    depth = torch.full((n,), 2.0)
    depth[:bad] = 1.2  # measured 80 cm in front of the wall: what a ray into unmapped space looks like
    robust, plain = Objective(default_tracking_losses(), outlier_factor=20.0), Objective(default_tracking_losses())
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # on 2 threads the first renders of a test process were seen to differ in the 5th digit
    try:
        with torch.no_grad():
            robust = robust(scene, origins, directions, rgb, depth)
            inliers_only = plain(scene, origins[bad:], directions[bad:], rgb[bad:], depth[bad:])
            everything = plain(scene, origins, directions, rgb, depth)
    finally:
        torch.set_num_threads(threads)
    assert torch.allclose(robust, inliers_only, rtol=1e-5)
    assert everything > 2 * robust
