"""Pure-PyTorch fast path: dense levels as images read with ``F.grid_sample``, hashed levels gathered.

Under the paper's sizing (H = N_max^2) every level is dense, so this is exact, not an approximation.
ATen's grid sampler is vectorised and returns the coordinate gradient that tracking needs. Runs on any
device; on CPU it is the fallback when the compiled kernel cannot be built.
"""

from __future__ import annotations

import itertools

import torch
import torch.nn.functional as F

from mute_slam.encoding.layout import HashGridLayout
from mute_slam.encoding.reference import cell_and_fraction


def _hashed_level(
    table: torch.Tensor, coords: torch.Tensor, inside: torch.Tensor, layout: HashGridLayout, level: int
) -> torch.Tensor:
    """All corners of one hashed level in one gather per sub-grid. Returns (N, F)."""
    res, offset = layout.resolutions[level], layout.offsets[level]
    bits = torch.tensor(list(itertools.product((0, 1), repeat=layout.dim)), device=coords.device)  # (C, D)
    feature = coords.new_zeros(coords.shape[0], layout.features)
    for p in range(coords.shape[1]):
        cell, frac = cell_and_fraction(coords[:, p], res)  # (N, D)
        corners = cell[:, None, :] + bits[None]  # (N, C, D)
        weights = torch.where(bits[None].bool(), frac[:, None, :], 1 - frac[:, None, :]).prod(dim=-1)
        rows = table[p, offset + layout.corner_index(level, corners)]  # (N, C, F)
        feature = feature + inside[:, None] * (weights[..., None] * rows).sum(dim=1)
    return feature


def encode_grid_sample(table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout) -> torch.Tensor:
    """Same contract as :func:`mute_slam.encoding.reference.encode_reference`."""
    n_points, n_grids, dim = coords.shape
    # grid_sample blends towards zero just outside the grid; the contract is exactly zero there.
    inside = ((coords >= 0) & (coords <= 1)).flatten(1).all(dim=-1).to(coords.dtype)  # (N,)
    # grid_sample's last axis is (x, y[, z]) = (i, j[, k]), which matches the dense index i + R j + R^2 k.
    grid = (2 * coords - 1).permute(1, 0, 2).reshape(n_grids, *([1] * (dim - 1)), n_points, dim)
    levels = []
    for level, (res, offset, size) in enumerate(zip(layout.resolutions, layout.offsets, layout.sizes)):
        if layout.hashed[level]:
            levels.append(_hashed_level(table, coords, inside, layout, level))
            continue
        image = table[:, offset : offset + size].reshape(n_grids, *([res] * dim), layout.features)
        image = image.movedim(-1, 1)  # (P, F, R, R[, R])
        sampled = F.grid_sample(image, grid, mode="bilinear", padding_mode="zeros", align_corners=True)
        sampled = sampled.reshape(n_grids, layout.features, n_points) * inside
        levels.append(sampled.sum(dim=0).t())
    return torch.cat(levels, dim=-1)
