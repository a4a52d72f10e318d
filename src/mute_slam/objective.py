"""The objective of tracking, mapping and BA: which rays count, and the sum of the loss terms over them."""

from __future__ import annotations

import torch
from torch import nn

from mute_slam.components.base import Loss
from mute_slam.errors import DataError
from mute_slam.map.scene import Scene


RAY_ENDS = ("far", "band", "surface")


class Objective(nn.Module):
    """Sum of ``losses`` over the rays that reach a sub-map (None if no ray does): by default those whose far bound
    (``far_factor`` times the measured depth) lies in one, as the paper's mapping section says; with
    ``ray_end`` ``surface``, those whose measured surface point does (its overview: "rays terminating outside
    all sub-maps are removed"). A ray whose surface lies in no sub-map has nothing to learn it with. Its
    samples beyond a sub-map's face (up to ``far_factor`` times the depth) are free space with no parameters:
    they carry no weight behind a learned surface and no gradient. Filtering on the far bound never trains a
    surface within 0.2 x its depth of the face of the box that holds it when no sub-map lies beyond (the room
    in the Replica layout: a wall 7 cm inside the first box's face stayed free space; filtering on the
    surface took Depth L1 from 16.7 to 6.6 cm, see docs/measurements.md). With ``outlier_factor`` > 0, rays
    whose rendered depth misses the measured one by that many times the median miss are left out too (the
    reference tracker's rule, 20x): rays into space the map has not learned yet, or onto moving or badly
    measured surfaces, would otherwise drag the pose. Without a term that reads colour (depth-only tracking),
    colour is not rendered at all. ``last_watched`` is the last value's sum over the terms tracking's lost-camera
    watch counts (``Loss.watched``; all of them if it counts none).

    Args:
        losses: the weighted terms (:mod:`mute_slam.components.losses`).
        outlier_factor: the outlier rule's factor; 0 keeps every ray.
        ray_end: ``surface`` keeps the rays whose measured surface point lies in a sub-map, ``band`` those whose
            TSDF band does to its far end (the depth plus the truncation: every sample the TSDF loss targets),
            ``far`` those whose far bound does. Tracking uses ``far``; mapping and BA ``mapping.ray_end`` (measured:
            docs/measurements.md, "The ray filter").
    """

    def __init__(self, losses: list[Loss], outlier_factor: float = 0.0, ray_end: str = "far") -> None:
        super().__init__()
        if outlier_factor < 0:
            raise DataError(f"outlier_factor must be >= 0, got {outlier_factor}")
        if ray_end not in RAY_ENDS:
            raise DataError(f"ray_end must be one of {', '.join(RAY_ENDS)}, got {ray_end!r}")
        self.losses = nn.ModuleList(losses)
        self.outlier_factor, self.ray_end = outlier_factor, ray_end
        self.reads_color = any(getattr(loss, "reads_color", True) for loss in losses)
        self.last_watched: torch.Tensor | None = None

    def forward(self, scene: Scene, origins: torch.Tensor, directions: torch.Tensor, rgb: torch.Tensor,
                depth: torch.Tensor) -> torch.Tensor | None:
        reach = depth
        if self.ray_end == "far":
            reach = depth * scene.renderer.far_factor
        elif self.ray_end == "band":
            reach = depth + scene.renderer.truncation
        keep = scene.multimap.route(origins + reach[:, None] * directions) >= 0
        if not bool(keep.any()):
            return None
        origins, directions, rgb, depth = origins[keep], directions[keep], rgb[keep], depth[keep]
        output = scene.render(origins, directions, depth, color=self.reads_color)
        if self.outlier_factor > 0:
            miss = (output.depth.detach() - depth).abs()
            inlier = miss < self.outlier_factor * miss.median()
            if bool(inlier.any()):
                output, rgb, depth = output.select(inlier), rgb[inlier], depth[inlier]
        terms = [loss(output, rgb, depth) for loss in self.losses]
        total = sum(terms)
        watched = [term.detach() for term, loss in zip(terms, self.losses) if getattr(loss, "watched", True)]
        self.last_watched = sum(watched) if watched else total.detach()
        return total
