"""The frame and the map's rendering of it at a small size, for the image panels of TensorBoard and Rerun."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from mute_slam.geometry import pixel_rays
from mute_slam.structures import Camera


@dataclass
class RenderedView:
    """Input and rendered colour (H, W, 3) float in [0, 1] and depth (H, W) metres (0 = no depth) at ``camera``."""

    camera: Camera
    rgb: np.ndarray
    depth: np.ndarray
    rendered_rgb: np.ndarray
    rendered_depth: np.ndarray


def as_uint8(rgb: np.ndarray) -> np.ndarray:
    """uint8 of a float colour image in [0, 1]."""
    return np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8)


@torch.no_grad()
def render_view(state, frame, width: int) -> RenderedView:
    """The frame resized to ``width`` and the map rendered from its estimated pose at the pixels with depth
    (deterministically: no sample jitter, so no random state is used). It renders through a view of the scene
    with a renderer of its own: with concurrency on, the mapper trains the scene's renderer meanwhile, and
    switching that one to strata centres would change the mapper's samples."""
    import cv2

    camera = frame.camera
    small = camera.scaled(width, max(1, round(width * camera.height / camera.width)))
    rgb = cv2.resize(frame.rgb.cpu().numpy(), (small.width, small.height), interpolation=cv2.INTER_AREA)
    depth = cv2.resize(frame.depth.cpu().numpy(), (small.width, small.height), interpolation=cv2.INTER_NEAREST)
    v, u = np.nonzero(depth > 0)
    rendered_rgb, rendered_depth = np.zeros_like(rgb), np.zeros_like(depth)
    if len(u) and len(state.scene.multimap):
        scene = state.scene.tracking_view()
        uv = torch.from_numpy(np.stack([u, v], 1))
        origins, directions = pixel_rays(uv, small, state.trajectory.pose(frame.index).cpu())
        with scene.deterministic_rendering():
            output = scene.render(origins, directions, torch.from_numpy(depth[v, u]))
        rendered_rgb[v, u] = output.rgb.clamp(0, 1).numpy()
        rendered_depth[v, u] = output.depth.numpy()
    return RenderedView(small, rgb, depth, rendered_rgb, rendered_depth)
