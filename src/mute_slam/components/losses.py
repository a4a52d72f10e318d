"""The four objectives of MUTE-SLAM (paper, Loss Functions): RGB, depth, free-space and TSDF.

Each is a :class:`Loss` that returns its weighted value; the total is their sum (paper eq. L_all).
Means follow the paper: per ray first, then over the rays that have points in the set.
"""

from __future__ import annotations

from typing import Literal

import torch

from mute_slam.components.base import Loss
from mute_slam.errors import DataError
from mute_slam.structures import RenderOutput


def _per_ray_mean(values: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean over rays of the per-ray mean of ``values`` (R, N) where ``mask``; rays with no point skipped."""
    count = mask.sum(dim=1)
    has = count > 0
    if not bool(has.any()):
        return values.sum() * 0.0
    per_ray = (values * mask).sum(dim=1)[has] / count[has]
    return per_ray.mean()


class RGBLoss(Loss):
    """L_rgb: squared error of rendered colour, averaged over rays and channels.

    Args:
        weight: lambda_rgb.
    """

    def __init__(self, weight: float = 5.0) -> None:
        super().__init__()
        self.weight = weight

    def forward(self, output: RenderOutput, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        return self.weight * ((output.rgb - rgb) ** 2).mean()


class DepthLoss(Loss):
    """L_depth: squared error of rendered depth (m^2), averaged over rays.

    Args:
        weight: lambda_depth.
    """

    reads_color = False

    def __init__(self, weight: float = 0.1) -> None:
        super().__init__()
        self.weight = weight

    def forward(self, output: RenderOutput, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        return self.weight * ((output.depth - depth) ** 2).mean()


class FreeSpaceLoss(Loss):
    """L_fs: samples farther than delta from the surface should have TSDF 1.

    The lost-camera watch does not count it (``watched``): where the camera moves into space inside a sub-map
    that no keyframe's rays crossed, every ray's first samples meet a field that has not learned it, and the
    term rises 20-400x at the right pose while the depth, TSDF and colour terms stay (the room in the Replica
    layout, frames 61-65, until mapping at frame 65 trains that space).

    Args:
        weight: lambda_fs.
        region: ``both`` sides of the band as the paper writes (|z - d| > delta), or only ``front``
            (z < d - delta) as the reference code does.
        margin: the set starts ``margin * delta`` in front of the measured depth (paper: 1). Along a ray at angle
            theta to a surface's normal a sample that far is only ``margin * delta * cos(theta)`` from the surface,
            where views more face-on trained the field below 1, so in tracking the term pushes the pose away from
            surfaces; 2 halves that bias at the reference tracking weights (``configs/7scenes.yaml`` uses it).
    """

    reads_color = False
    watched = False

    def __init__(self, weight: float = 5.0, region: Literal["both", "front"] = "front", margin: float = 1.0) -> None:
        super().__init__()
        if region not in ("both", "front"):
            raise DataError(f"free-space region must be 'both' or 'front', got {region!r}")
        if margin < 1:
            raise DataError(f"free-space margin must be at least 1 (in units of the truncation), got {margin}")
        self.weight, self.region, self.margin = weight, region, float(margin)

    def forward(self, output: RenderOutput, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        gap = output.z - depth[:, None]
        start = self.margin * output.truncation
        mask = gap < -start
        if self.region == "both":
            mask = mask | (gap > start)
        return self.weight * _per_ray_mean((output.tsdf - 1) ** 2, mask)


class TSDFLoss(Loss):
    """L_tsdf = L_mid + L_tail: near the surface, s * delta should equal d - z.

    Samples within ``mid_band * delta`` of the surface weigh ``mid_weight``, the rest of the band
    (up to delta) ``tail_weight``. The residual is measured in metres.

    Args:
        mid_weight: lambda_mid.
        tail_weight: lambda_tail.
        mid_band: half-width of the middle set in units of delta (paper: 0.4).
    """

    reads_color = False

    def __init__(self, mid_weight: float = 200.0, tail_weight: float = 10.0, mid_band: float = 0.4) -> None:
        super().__init__()
        if not 0 < mid_band <= 1:
            raise DataError(f"mid_band must be in (0, 1], got {mid_band}")
        self.mid_weight, self.tail_weight, self.mid_band = mid_weight, tail_weight, mid_band

    def forward(self, output: RenderOutput, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        delta = output.truncation
        gap = (depth[:, None] - output.z).abs()
        residual = (output.tsdf * delta - (depth[:, None] - output.z)) ** 2
        mid = gap <= self.mid_band * delta
        tail = (gap <= delta) & ~mid
        return self.mid_weight * _per_ray_mean(residual, mid) + self.tail_weight * _per_ray_mean(residual, tail)
