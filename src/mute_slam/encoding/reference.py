"""The reference hash-grid lookup: one gather per (sub-grid, level, corner), autograd does the rest.

Slow (hundreds of small gathers per call) but obviously right; every other backend is tested against it.
Runs on any device.
"""

from __future__ import annotations

import itertools

import torch

from mute_slam.encoding.layout import HashGridLayout


def cell_and_fraction(u: torch.Tensor, resolution: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Lower corner vertex (int64) and fractional position of normalised coordinates ``u`` in [0, 1]."""
    x = u * (resolution - 1)
    cell = torch.floor(x).clamp(0, resolution - 2)
    return cell.long(), x - cell


def encode_reference(table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout) -> torch.Tensor:
    """Interpolated features summed over sub-grids.

    Args:
        table: (P, E, F) table of P sub-grids (E = ``layout.n_rows``).
        coords: (N, P, D) normalised coordinates in [0, 1]; a point with any coordinate outside (on any
            sub-grid: for the tri-plane, a point outside the box) gets zeros.

    Returns:
        (N, L * F) features, level-major.
    """
    inside = ((coords >= 0) & (coords <= 1)).flatten(1).all(dim=-1)  # (N,)
    levels = []
    for level, (res, offset) in enumerate(zip(layout.resolutions, layout.offsets)):
        feature = coords.new_zeros(coords.shape[0], layout.features)
        for p in range(coords.shape[1]):
            cell, frac = cell_and_fraction(coords[:, p], res)
            for bits in itertools.product((0, 1), repeat=layout.dim):
                corner = cell + torch.tensor(bits, device=cell.device)
                weight = torch.ones_like(frac[:, 0])
                for d, bit in enumerate(bits):
                    weight = weight * (frac[:, d] if bit else 1 - frac[:, d])
                rows = table[p, offset + layout.corner_index(level, corner)]
                feature = feature + (weight * inside)[:, None] * rows
        levels.append(feature)
    return torch.cat(levels, dim=-1)
