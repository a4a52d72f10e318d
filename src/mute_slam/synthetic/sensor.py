"""An RGB-D sensor model for the synthetic scenes, which can be switched off for exact depth."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class SensorModel:
    """Kinect-like corruption of exact renders.

    Args:
        depth_noise: (a, b) of the axial noise std a + b (z - 0.4)^2 in metres (Nguyen et al. 2012).
        grazing_cos: depth is missing where |cos(angle between ray and surface normal)| is below this.
        max_range: depth beyond this (metres) is missing.
        colour_noise: std of additive Gaussian colour noise.
    """

    depth_noise: tuple[float, float] = (0.0012, 0.0019)
    grazing_cos: float = 0.12
    max_range: float = 6.0
    colour_noise: float = 0.01

    def apply(
        self, rgb: torch.Tensor, depth: torch.Tensor, cos_incidence: torch.Tensor, generator: torch.Generator
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Noisy (rgb (H, W, 3), depth (H, W)) from exact ones; ``cos_incidence`` (H, W) per pixel."""
        a, b = self.depth_noise
        sigma = a + b * (depth - 0.4).clamp_min(0) ** 2
        noisy = depth + sigma * torch.randn(depth.shape, generator=generator)
        missing = (cos_incidence.abs() < self.grazing_cos) | (depth > self.max_range) | (depth <= 0)
        noisy = torch.where(missing, torch.zeros_like(noisy), noisy.clamp_min(0))
        rgb = (rgb + self.colour_noise * torch.randn(rgb.shape, generator=generator)).clamp(0, 1)
        return rgb, noisy
