"""The paper's tri-plane hash encoding: three orthogonal 2-D hash grids whose features are summed."""

from __future__ import annotations

import torch

from mute_slam.components.hash_encoder import HashGridEncoder


class TriPlaneHashEncoder(HashGridEncoder):
    """MUTE-SLAM's encoder: planes xy, xz and yz, each a 2-D multi-resolution hash grid (Instant-NGP).

    A point is projected orthogonally onto each plane, interpolated bilinearly at every level, and the
    three plane outputs are summed: F(p) = E_xy(p) + E_xz(p) + E_yz(p). A sub-map holds one of these for
    the TSDF and one for colour. Arguments as in :class:`HashGridEncoder`.
    """

    n_grids = 3
    grid_dim = 2

    def grid_coordinates(self, u: torch.Tensor) -> torch.Tensor:
        # Planes xy, xz, yz as strided views: their backward is three slice copies, where selecting the columns
        # by index lists costs three accumulating index_put passes (5x the time at 48,000 points, same bits).
        return torch.stack((u[:, 0:2], u[:, 0::2], u[:, 1:3]), dim=1)
