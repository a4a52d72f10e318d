"""Shared machinery of the hash-grid encoders: table sizing from the box volume and the lookup call."""

from __future__ import annotations

import torch
from torch import nn

from mute_slam.components.base import Encoder
from mute_slam.encoding import (Backend, HashGridLayout, cpp_kernel, finest_resolution, hash_grid_encode_tables,
                                resolve_backend, table_size)
from mute_slam.errors import DataError


class HashGridEncoder(Encoder):
    """P summed ``dim``-dimensional multi-resolution hash grids over a sub-map box.

    N_max and the table size H follow the box volume V (paper, Tri-plane Hash Encoding):
    N_max = floor(resolution_factor * V^(1/3)) and H = N_max^2 (``power_of_two_table`` rounds H down to a
    power of two as the reference code does). A level whose vertices fit H rows is dense, others hashed.

    Args:
        bound: (2, 3) box ``[min; max]`` in metres.
        n_levels: resolution levels L.
        base_resolution: coarsest resolution N_min.
        features_per_level: features per level (chi).
        resolution_factor: the factor of N_max (paper 50, reference code 100).
        power_of_two_table: round H down to a power of two (reference code).
        table_factor: multiplies H (the 3-D grid ablation uses 3).
        init_scale: tables start uniform in [-init_scale, init_scale].
        backend: ``auto`` (compiled kernel on CPU, grid_sample elsewhere), ``cpp``, ``torch`` or ``reference``.
    """

    n_grids: int = 1
    grid_dim: int = 3

    def __init__(
        self,
        bound: torch.Tensor,
        n_levels: int = 16,
        base_resolution: int = 16,
        features_per_level: int = 2,
        resolution_factor: float = 50.0,
        power_of_two_table: bool = False,
        table_factor: int = 1,
        init_scale: float = 1e-4,
        backend: Backend = "auto",
    ) -> None:
        super().__init__(bound)
        if resolution_factor <= 0 or table_factor < 1 or init_scale < 0:
            raise DataError(
                f"invalid encoder options: resolution_factor={resolution_factor}, "
                f"table_factor={table_factor}, init_scale={init_scale}"
            )
        volume = float((self.bound[1] - self.bound[0]).prod())
        self.finest = finest_resolution(volume, resolution_factor)
        self.max_rows = table_size(self.finest, power_of_two_table) * table_factor
        self.layout = HashGridLayout.create(
            self.grid_dim, n_levels, base_resolution, self.finest, self.max_rows, features_per_level
        )
        self.backend = backend
        table = torch.empty(self.n_grids, self.layout.n_rows, features_per_level)
        self.table = nn.Parameter(table.uniform_(-init_scale, init_scale))

    @property
    def out_dim(self) -> int:
        return self.layout.out_dim

    def grid_coordinates(self, u: torch.Tensor) -> torch.Tensor:
        """Box coordinates (N, 3) in [0, 1] to per-grid coordinates (N, P, D)."""
        raise NotImplementedError

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.encode_with([], x)[0]

    def shares_lookup_with(self, other: Encoder) -> bool:
        """Whether ``other`` reads the same corners for every point (same class, box, layout and backend), so
        both can be encoded in one pass (:meth:`encode_with`)."""
        return (type(other) is type(self) and other.layout == self.layout and other.backend == self.backend
                and bool(torch.equal(other.bound, self.bound)))

    def encode_with(self, others: list[HashGridEncoder], x: torch.Tensor) -> list[torch.Tensor]:
        """Features of this encoder and of ``others`` (see :meth:`shares_lookup_with`) at ``x``, one pass."""
        u = self.normalise(x)
        tables = [self.table, *(other.table for other in others)]
        # Every backend gives zeros to a point with a grid coordinate outside [0, 1], so a point outside the
        # box gets zeros even where it projects inside some plane.
        return hash_grid_encode_tables(tables, self.grid_coordinates(u), self.layout, self.backend, self.sparse_grad)

    @staticmethod
    def encode_owned(groups: list[list[HashGridEncoder]], x: torch.Tensor, owner: torch.Tensor,
                     counts: list[int]) -> list[torch.Tensor] | None:
        """Features of points ``x`` (N, 3) each encoded by the group ``groups[owner[n]]`` (a sub-map's encoders,
        sharing their lookup; owner -1: zeros), in one compiled-kernel pass over all groups, as the groups would
        give one by one on their own points; ``x`` is in every owner's frame, ``counts`` the points each group owns
        (a group without any gets no table gradient, as if it had not been called). None where the groups cannot
        share a pass (not all the same kind of grid on the compiled kernel with dense gradients, or unequal group
        sizes): then encode them one by one."""
        first = groups[0][0]
        encoders = [encoder for group in groups for encoder in group]
        if (any(len(group) != len(groups[0]) for group in groups)
                or any(type(e) is not type(first) or e.backend != first.backend or e.sparse_grad
                       or e.table.dtype != torch.float32 or e.layout.n_levels != first.layout.n_levels
                       or e.layout.features != first.layout.features for e in encoders)
                or resolve_backend(first.backend, x.device) != "cpp"):
            return None
        bounds = torch.stack([group[0].bound for group in groups])  # (K, 2, 3)
        box = owner.clamp_min(0)
        u = (x - bounds[box, 0]) / (bounds[:, 1] - bounds[:, 0])[box]  # normalise()'s arithmetic, per owner
        tables = [[e.table if count else e.table.detach() for e in group] for group, count in zip(groups, counts)]
        return cpp_kernel.encode_cpp_owned(tables,
                                           [group[0].layout for group in groups], first.grid_coordinates(u), owner)

    def count_collisions(self, x: torch.Tensor) -> int:
        """Table rows that two or more distinct grid vertices of the points ``x`` (N, 3) share.

        Counted over every level and grid, for all corners the points touch: (distinct vertices) minus
        (distinct rows they land in).
        """
        coords = self.grid_coordinates(self.normalise(x))
        total = 0
        bits = torch.cartesian_prod(*[torch.tensor([0, 1])] * self.grid_dim).reshape(-1, self.grid_dim)
        for level, res in enumerate(self.layout.resolutions):
            strides = res ** torch.arange(self.grid_dim)
            for p in range(self.n_grids):
                cell = torch.floor(coords[:, p] * (res - 1)).clamp(0, res - 2).long()
                ids = ((cell[:, None, :] + bits[None]) * strides).sum(-1).unique()  # one id per distinct vertex
                vertices = torch.stack([(ids // res**d) % res for d in range(self.grid_dim)], dim=-1)
                total += ids.numel() - self.layout.corner_index(level, vertices).unique().numel()
        return total
