"""The 3-D hash grid of the paper's "w/o tri-plane" ablation."""

from __future__ import annotations

import torch

from mute_slam.components.hash_encoder import HashGridEncoder
from mute_slam.encoding import Backend


class GridHashEncoder(HashGridEncoder):
    """One 3-D multi-resolution hash grid with trilinear interpolation (Instant-NGP, Co-SLAM style).

    For the ablation its table is three times the tri-plane's H (``table_factor=3``), so both have about
    the same capacity. Arguments as in :class:`HashGridEncoder`.
    """

    n_grids = 1
    grid_dim = 3

    def __init__(
        self,
        bound: torch.Tensor,
        n_levels: int = 16,
        base_resolution: int = 16,
        features_per_level: int = 2,
        resolution_factor: float = 50.0,
        power_of_two_table: bool = False,
        table_factor: int = 3,
        init_scale: float = 1e-4,
        backend: Backend = "auto",
    ) -> None:
        super().__init__(
            bound, n_levels, base_resolution, features_per_level, resolution_factor,
            power_of_two_table, table_factor, init_scale, backend,
        )

    def grid_coordinates(self, u: torch.Tensor) -> torch.Tensor:
        return u[:, None, :]
