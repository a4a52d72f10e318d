"""The objective of tracking, mapping and BA: which rays count, and the sum of the loss terms over them."""

from __future__ import annotations

import torch
from torch import nn

from mute_slam.components.base import Loss
from mute_slam.errors import DataError
from mute_slam.map.scene import Scene


class Objective(nn.Module):
    """Sum of ``losses`` over the rays whose far bound lies inside a sub-map (None if no ray does).

    A ray whose far bound (``far_factor`` times its measured depth) is outside every sub-map would be
    rendered against free space it was never allowed to learn. With ``outlier_factor`` > 0, rays whose
    rendered depth misses the measured one by that many times the median miss are left out too (the
    reference tracker's rule, 20x): rays into space the map has not learned yet, or onto moving or badly
    measured surfaces, would otherwise drag the pose. Without a term that reads colour (depth-only
    tracking), colour is not rendered at all.

    Args:
        losses: the weighted terms (:mod:`mute_slam.components.losses`).
        outlier_factor: the outlier rule's factor; 0 keeps every ray.
    """

    def __init__(self, losses: list[Loss], outlier_factor: float = 0.0) -> None:
        super().__init__()
        if outlier_factor < 0:
            raise DataError(f"outlier_factor must be >= 0, got {outlier_factor}")
        self.losses = nn.ModuleList(losses)
        self.outlier_factor = outlier_factor
        self.reads_color = any(getattr(loss, "reads_color", True) for loss in losses)

    def forward(self, scene: Scene, origins: torch.Tensor, directions: torch.Tensor, rgb: torch.Tensor,
                depth: torch.Tensor) -> torch.Tensor | None:
        far = origins + (depth * scene.renderer.far_factor)[:, None] * directions
        keep = scene.multimap.route(far) >= 0
        if not bool(keep.any()):
            return None
        origins, directions, rgb, depth = origins[keep], directions[keep], rgb[keep], depth[keep]
        output = scene.render(origins, directions, depth, color=self.reads_color)
        if self.outlier_factor > 0:
            miss = (output.depth.detach() - depth).abs()
            inlier = miss < self.outlier_factor * miss.median()
            if bool(inlier.any()):
                output, rgb, depth = output.select(inlier), rgb[inlier], depth[inlier]
        return sum(loss(output, rgb, depth) for loss in self.losses)
