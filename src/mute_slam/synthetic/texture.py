"""Procedural solid textures: colour as a function of world position, with detail at several scales.

Photometric tracking needs image gradients at every scale the renderer sees, so each surface mixes value
noise at four octaves with a pattern (tiles, stripes or blotches). Colour depends only on the surface
point and its normal (fixed light), never on the view, so frames agree with each other. The noise is a
fixed periodic random lattice read with trilinear interpolation, which keeps shading vectorised.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import torch
import torch.nn.functional as F

PATTERNS = ("noise", "tiles", "stripes")
OCTAVES = (1.0, 3.7, 13.1, 41.0)  # multiples of a material's base frequency
_OCTAVE_WEIGHTS = torch.tensor([0.4, 0.3, 0.2, 0.1])
_LATTICE = 32  # small enough to stay in cache (4 x 33^3 floats)
_LIGHT = F.normalize(torch.tensor([0.4, 0.25, 0.88]), dim=0)


@dataclass
class Material:
    """Appearance of one primitive.

    Args:
        colour: base RGB in [0, 1].
        pattern: one of ``noise``, ``tiles`` or ``stripes``.
        scale: base spatial frequency in 1/m.
        contrast: strength of the pattern and noise (0 = flat colour).
        seed: decorrelates the noise of different primitives.
    """

    colour: tuple[float, float, float]
    pattern: str = "noise"
    scale: float = 2.0
    contrast: float = 0.5
    seed: int = 0

    def __post_init__(self) -> None:
        if self.pattern not in PATTERNS:
            raise ValueError(f"unknown texture pattern {self.pattern!r}; choose one of {', '.join(PATTERNS)}")


@lru_cache(maxsize=1)
def _lattice() -> torch.Tensor:
    """(4, 1, L+1, L+1, L+1) random values per octave; the last slice repeats the first (periodic)."""
    values = torch.rand(len(OCTAVES), 1, _LATTICE, _LATTICE, _LATTICE, generator=torch.Generator().manual_seed(12345))
    return F.pad(values, (0, 1, 0, 1, 0, 1), mode="circular")


def value_noise(points: torch.Tensor, frequency: torch.Tensor) -> torch.Tensor:
    """(N, 4) noise in [0, 1] at the four octaves of per-point base ``frequency`` (N,) for points (N, 3)."""
    octaves = torch.tensor(OCTAVES)
    x = points[None] * (frequency[None, :, None] * octaves[:, None, None])  # (4, N, 3) lattice units
    grid = torch.remainder(x, _LATTICE) * (2.0 / _LATTICE) - 1  # the lattice tiles space periodically
    sampled = F.grid_sample(_lattice(), grid[:, None, None], mode="bilinear", align_corners=True)
    return sampled.reshape(len(OCTAVES), -1).t()


def pack_materials(materials: list[Material]) -> torch.Tensor:
    """(M, 9) packed per-material parameters: colour (3), scale, contrast, pattern, noise offset (3)."""
    rows = []
    for m in materials:
        offset = torch.rand(3, generator=torch.Generator().manual_seed(m.seed % (2**31))) * 1000
        rows.append(torch.tensor([*m.colour, m.scale, m.contrast, PATTERNS.index(m.pattern), *offset.tolist()]))
    return torch.stack(rows)


def shade(points: torch.Tensor, normals: torch.Tensor, materials: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """RGB (N, 3) in [0, 1] of surface points hit on primitives ``index`` (N,), -1 for background (black).

    ``materials`` is the (M, 9) table of :func:`pack_materials`.
    """
    params = materials[index.clamp_min(0)]  # one gather for every parameter
    colour, scale, contrast = params[:, 0:3], params[:, 3], params[:, 4]
    pattern_id, offset = params[:, 5].long(), params[:, 6:9]
    p = torch.nan_to_num(points, posinf=0.0, neginf=0.0)
    noise = value_noise(p + offset, scale)  # (N, 4)
    detail = noise @ _OCTAVE_WEIGHTS
    tiles = 0.35 + 0.65 * (torch.floor(p * scale[:, None]).long().sum(-1) % 2).float()
    stripes = 0.5 + 0.5 * torch.sin(2 * torch.pi * scale * 3 * (p[:, 0] + p[:, 1] + 0.3 * detail))
    pattern = torch.where(pattern_id == 0, detail, torch.where(pattern_id == 1, tiles, stripes))
    value = 1 - contrast + contrast * (0.5 * pattern + 0.5 * (noise[:, 2] + noise[:, 3]))
    tint = 0.8 + 0.4 * noise[:, 1:2] * colour
    light = 0.55 + 0.45 * (normals @ _LIGHT).abs()
    rgb = (colour * (value * light)[:, None] * tint).clamp(0, 1)
    return torch.where((index >= 0)[:, None], rgb, torch.zeros_like(rgb))
