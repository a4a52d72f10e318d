"""Level layout of a multi-resolution hash grid (Instant-NGP), shared by every backend.

This module is the specification the backends implement: level ``l`` has ``resolutions[l]`` vertices per
axis (align-corners: coordinate 0 is the first vertex, 1 the last), and occupies ``sizes[l]`` rows of the
table starting at ``offsets[l]``. A level whose ``resolution ** dim`` vertices fit its rows is indexed
densely; a bigger one goes through the spatial hash.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

# Instant-NGP's primes; the first axis is not multiplied (prime 1), as in its paper and torch-ngp.
HASH_PRIMES = (1, 2654435761, 805459861)


def finest_resolution(volume: float, factor: float = 50.0) -> int:
    """The paper's N_max = floor(factor * V^(1/3)) for a sub-map of volume V (m^3).

    A tiny epsilon keeps exact cubes exact (64 ** (1/3) is 3.9999999999999996 in floating point).
    """
    if not volume > 0:
        raise ValueError(f"sub-map volume must be positive, got {volume}")
    return int(math.floor(factor * volume ** (1.0 / 3.0) + 1e-9))


def table_size(n_max: int, power_of_two: bool = False) -> int:
    """The paper's H = N_max^2 rows per level, or the reference code's 2^floor(log2(N_max^2))."""
    rows = n_max * n_max
    return 2 ** int(math.floor(math.log2(rows))) if power_of_two else rows


@dataclass(frozen=True)
class HashGridLayout:
    """Resolutions, row counts and offsets of the levels of one ``dim``-dimensional hash grid.

    Args:
        dim: 2 for a plane, 3 for a volume grid.
        resolutions: vertices per axis of each level, coarse to fine.
        sizes: table rows of each level (``min(resolution ** dim, table size)``).
        features: features per level (the paper's chi).
    """

    dim: int
    resolutions: tuple[int, ...]
    sizes: tuple[int, ...]
    features: int

    @classmethod
    def create(
        cls, dim: int, n_levels: int, base_resolution: int, finest: int, max_rows: int, features: int
    ) -> HashGridLayout:
        """Geometric resolutions from ``base_resolution`` to ``finest`` over ``n_levels`` levels."""
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim}")
        if n_levels < 1 or base_resolution < 2 or features < 1 or max_rows < 1:
            raise ValueError(
                f"invalid hash grid: n_levels={n_levels}, base_resolution={base_resolution}, "
                f"features={features}, max_rows={max_rows}"
            )
        finest = max(finest, base_resolution)
        growth = (finest / base_resolution) ** (1.0 / (n_levels - 1)) if n_levels > 1 else 1.0
        resolutions = tuple(
            max(2, int(math.floor(base_resolution * growth**level + 1e-6))) for level in range(n_levels)
        )
        sizes = tuple(min(r**dim, max_rows) for r in resolutions)
        return cls(dim, resolutions, sizes, features)

    @property
    def n_levels(self) -> int:
        return len(self.resolutions)

    @property
    def offsets(self) -> tuple[int, ...]:
        out, total = [], 0
        for size in self.sizes:
            out.append(total)
            total += size
        return tuple(out)

    @property
    def n_rows(self) -> int:
        """Total rows of one grid's table (all levels)."""
        return sum(self.sizes)

    @property
    def hashed(self) -> tuple[bool, ...]:
        return tuple(r**self.dim > s for r, s in zip(self.resolutions, self.sizes))

    @property
    def out_dim(self) -> int:
        return self.n_levels * self.features

    def level_tensors(self, device: torch.device | str = "cpu") -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(resolutions, offsets, sizes) as int64 tensors, the form the compiled kernel takes."""
        as_tensor = lambda values: torch.tensor(values, dtype=torch.int64, device=device)  # noqa: E731
        return as_tensor(self.resolutions), as_tensor(self.offsets), as_tensor(self.sizes)

    def corner_index(self, level: int, vertex: torch.Tensor) -> torch.Tensor:
        """Row (within the level) of integer vertices ``vertex`` (..., dim), dense or hashed."""
        res, size = self.resolutions[level], self.sizes[level]
        if not self.hashed[level]:
            index = torch.zeros_like(vertex[..., 0])
            stride = 1
            for d in range(self.dim):
                index = index + vertex[..., d] * stride
                stride *= res
            return index % size
        hashed = torch.zeros_like(vertex[..., 0])
        for d in range(self.dim):
            hashed = hashed ^ ((vertex[..., d] * HASH_PRIMES[d]) & 0xFFFFFFFF)
        return hashed % size
