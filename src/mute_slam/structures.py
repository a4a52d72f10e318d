"""Typed containers passed between components.

Conventions, everywhere in mute-slam: poses are camera-to-world 4x4 float tensors in metres with OpenCV
camera axes (x right, y down, z forward); depth is metres along the optical axis, 0 = invalid; colour is
float in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class RenderOutput:
    """What a renderer returns for R rays with N samples each.

    Args:
        rgb: (R, 3) rendered colour in [0, 1].
        depth: (R,) rendered depth in metres.
        weights: (R, N) compositing weights; each row sums to at most 1.
        z: (R, N) sample depths in metres, sorted along each ray.
        tsdf: (R, N) truncated SDF at the samples, in units of ``truncation`` (in [-1, 1]).
        truncation: the TSDF truncation distance delta in metres.
    """

    rgb: torch.Tensor
    depth: torch.Tensor
    weights: torch.Tensor
    z: torch.Tensor
    tsdf: torch.Tensor
    truncation: float

    def __post_init__(self) -> None:
        rays, samples = self.z.shape
        for name, shape in (
            ("rgb", (rays, 3)),
            ("depth", (rays,)),
            ("weights", (rays, samples)),
            ("tsdf", (rays, samples)),
        ):
            if tuple(getattr(self, name).shape) != shape:
                raise ValueError(f"RenderOutput.{name} has shape {tuple(getattr(self, name).shape)}, expected {shape}")
