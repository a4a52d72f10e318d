"""Sub-map allocation (paper, Multi-map Scene Representation): when a new sub-map is due, and its box.

A policy of the SLAM loop, which asks it right after tracking, every frame; it decides, the loop creates.
"""

from __future__ import annotations

import torch

from mute_slam.errors import DataError
from mute_slam.geometry import backproject
from mute_slam.keyframes import valid_pixels
from mute_slam.map.multi_map import MultiMap
from mute_slam.structures import Frame


class SubmapAllocation:
    """A new sub-map when too much of the current view lies outside every existing one.

    After tracking, ``samples`` valid depth pixels are back-projected with the estimated pose; points
    whose squared distance to their centroid exceeds ``outlier_factor`` times the mean are dropped as
    outliers, and the camera centre is added. If the fraction of points outside every sub-map exceeds
    ``threshold`` (P), a sub-map is due whose box is the out-of-bounds points and the camera position
    expanded by ``expand`` (l) metres on every side. The first frame always gets the first sub-map.

    Args:
        threshold: P (paper: 0.2 for Replica, 0.25 for the other data sets).
        expand: l in metres (paper: 1 Replica, 1.5 ScanNet, 2.5 Apartment, 3 TUM).
        samples: points sampled per frame.
        outlier_factor: outlier cut on squared distance to the centroid, in multiples of its mean.
        max_extent: the longest side a sub-map may have, in metres; a longer one means depth in the wrong
            units (its tables would not fit in memory), an error naming the frame.
        depth_factor: the points lie at this many times the measured depth: 1 the surface (the paper); the
            renderer's ``far_factor`` (1.2) the far bounds that the objective's ray filter tests, so that no
            surface in view is left without a sub-map that holds its rays' far bounds.
    """

    def __init__(self, threshold: float = 0.25, expand: float = 1.5, samples: int = 1000,
                 outlier_factor: float = 10.0, max_extent: float = 50.0, depth_factor: float = 1.0) -> None:
        if not 0 <= threshold < 1:
            raise DataError(f"submaps.threshold must be in [0, 1), got {threshold}")
        if expand <= 0 or samples < 1 or outlier_factor <= 0 or max_extent <= 2 * expand or depth_factor < 1:
            raise DataError(f"invalid submaps options: expand={expand}, samples={samples}, "
                            f"outlier_factor={outlier_factor}, max_extent={max_extent} (must exceed 2 x expand), "
                            f"depth_factor={depth_factor} (must be >= 1)")
        self.threshold, self.expand, self.samples, self.outlier_factor = threshold, expand, samples, outlier_factor
        self.max_extent, self.depth_factor = max_extent, depth_factor
        self.last_outside_fraction = float("nan")

    def points(self, frame: Frame, pose: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        """Inlier world points of the frame plus the camera centre, (N + 1, 3)."""
        uv = valid_pixels(frame)
        if uv.shape[0] == 0:
            return pose[:3, 3][None].clone()
        uv = uv[torch.randint(0, uv.shape[0], (self.samples,), generator=generator)]
        points = backproject(uv, frame.depth[uv[:, 1], uv[:, 0]] * self.depth_factor, frame.camera, pose)
        squared = ((points - points.mean(0)) ** 2).sum(-1)
        points = points[squared < self.outlier_factor * squared.mean()]
        return torch.cat([points, pose[:3, 3][None]])

    def new_bound(self, multimap: MultiMap, frame: Frame, pose: torch.Tensor,
                  generator: torch.Generator) -> torch.Tensor | None:
        """The (2, 3) box of the sub-map ``frame`` (tracked at ``pose``) needs, or None if none is due."""
        points = self.points(frame, pose, generator)
        outside = points if len(multimap) == 0 else points[multimap.route(points) < 0]
        self.last_outside_fraction = outside.shape[0] / points.shape[0]
        if len(multimap) and self.last_outside_fraction <= self.threshold:
            return None
        region = torch.cat([outside, pose[:3, 3][None]])
        bound = torch.stack([region.min(0).values - self.expand, region.max(0).values + self.expand])
        extent = float((bound[1] - bound[0]).max())
        if extent > self.max_extent:
            depth = frame.depth[frame.depth > 0]
            raise DataError(f"{frame.describe()}: a new sub-map would span {extent:.3g} m, more than "
                            f"submaps.max_extent {self.max_extent:g} m (median depth {float(depth.median()):.3g} m): check "
                            "--data.depth_scale (raw depth units per metre)")
        return bound

    def state_dict(self) -> dict:
        return {"last_outside_fraction": self.last_outside_fraction}

    def load_state_dict(self, state_dict: dict) -> None:
        self.last_outside_fraction = state_dict["last_outside_fraction"]
