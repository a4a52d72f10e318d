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
_LATTICE = 64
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
    grid = torch.remainder(x, _LATTICE) / _LATTICE * 2 - 1
    sampled = F.grid_sample(_lattice(), grid[:, None, None], mode="bilinear", align_corners=True)
    return sampled.reshape(len(OCTAVES), -1).t()


def _table(materials: list[Material]) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    offsets = torch.stack([torch.rand(3, generator=g.manual_seed(m.seed % (2**31))) * 1000 for m in materials])
    return {
        "colour": torch.tensor([m.colour for m in materials]),
        "scale": torch.tensor([m.scale for m in materials]),
        "contrast": torch.tensor([m.contrast for m in materials]),
        "pattern": torch.tensor([PATTERNS.index(m.pattern) for m in materials]),
        "offset": offsets,
    }


def shade(points: torch.Tensor, normals: torch.Tensor, materials: list[Material], index: torch.Tensor) -> torch.Tensor:
    """RGB (N, 3) in [0, 1] of surface points hit on primitives ``index`` (N,), -1 for background (black)."""
    rgb = torch.zeros(points.shape[0], 3)
    hit = (index >= 0).nonzero().squeeze(1)
    if hit.numel() == 0:
        return rgb
    table = _table(materials)
    m = index[hit]
    p, scale, contrast = points[hit], table["scale"][m], table["contrast"][m]
    noise = value_noise(p + table["offset"][m], scale)  # (n, 4)
    detail = noise @ _OCTAVE_WEIGHTS
    tiles = 0.35 + 0.65 * (torch.floor(p * scale[:, None]).long().sum(-1) % 2).float()
    stripes = 0.5 + 0.5 * torch.sin(2 * torch.pi * scale * 3 * (p[:, 0] + p[:, 1] + 0.3 * detail))
    pattern = torch.stack([detail, tiles, stripes], dim=-1).gather(1, table["pattern"][m][:, None]).squeeze(1)
    value = 1 - contrast + contrast * (0.5 * pattern + 0.5 * (noise[:, 2] + noise[:, 3]))
    tint = 0.8 + 0.4 * noise[:, 1:2] * table["colour"][m]
    light = 0.55 + 0.45 * (normals[hit] @ _LIGHT).abs()
    rgb[hit] = (table["colour"][m] * value[:, None] * tint * light[:, None]).clamp(0, 1)
    return rgb
