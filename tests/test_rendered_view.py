"""The image callbacks' render of a frame: the map as it is, through a renderer the mapper does not use."""

from __future__ import annotations

import torch

from mute_slam.callbacks.rendered_view import render_view
from mute_slam.data import SyntheticDataset
from mute_slam.geometry import pixel_rays
from mute_slam.loops import MappingConfig, TrackingConfig
from mute_slam.system import MuteSLAM


def test_render_view_leaves_the_mappers_renderer_alone_and_shows_its_map(tmp_path):
    frames = SyntheticDataset("room", frames=2, width=80, height=60, root=tmp_path)
    torch.manual_seed(0)
    system = MuteSLAM(tracking=TrackingConfig(iters=2, rays=200),
                      mapping=MappingConfig(every=1, iters=2, rays=400, first_iters=20))
    for index in range(len(frames)):
        system.step(frames[index])
    scene, frame = system.state.scene, frames[1]
    own_calls: list[bool] = []  # a copied renderer carries the hook too, so the hook checks which one it is
    scene.renderer.register_forward_pre_hook(
        lambda module, args: own_calls.append(module.training) if module is scene.renderer else None)
    assert scene.renderer.training

    view = render_view(system.state, frame, width=40)

    # The scene's own renderer was neither called nor switched to strata centres (with concurrency on, the
    # mapper may be rendering with it at that moment).
    assert own_calls == [] and scene.renderer.training
    # What it shows is the scene's map: the same depth as a deterministic render of the scene itself.
    v, u = (torch.from_numpy(view.depth) > 0).nonzero(as_tuple=True)
    assert len(u) > 100
    origins, directions = pixel_rays(torch.stack([u, v], 1), view.camera, system.state.trajectory.pose(frame.index))
    with torch.no_grad(), scene.deterministic_rendering():
        expected = scene.render(origins, directions, torch.from_numpy(view.depth)[v, u])
    assert torch.allclose(torch.from_numpy(view.rendered_depth)[v, u], expected.depth, atol=1e-6)
    assert torch.allclose(torch.from_numpy(view.rendered_rgb)[v, u], expected.rgb.clamp(0, 1), atol=1e-6)
