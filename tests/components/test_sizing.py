"""Table sizes and finest resolutions from the sub-map volume (paper eqs. N_max and H)."""

from __future__ import annotations

import pytest
import torch

from mute_slam.components import GridHashEncoder, TriPlaneHashEncoder
from mute_slam.encoding import HashGridLayout, finest_resolution, table_size


@pytest.mark.parametrize("volume, n_max", [(1.0, 50), (8.0, 100), (64.0, 200), (0.5, 39), (343.0, 350)])
def test_paper_finest_resolution(volume, n_max):
    assert finest_resolution(volume) == n_max
    assert table_size(n_max) == n_max**2


def test_reference_code_options():
    assert finest_resolution(1.0, factor=100) == 100
    assert table_size(100, power_of_two=True) == 2**13  # 10000 rounds down to 8192
    assert table_size(363, power_of_two=True) == 2**17


def test_invalid_volume_is_rejected():
    with pytest.raises(ValueError, match="volume"):
        finest_resolution(0.0)


def test_paper_sizing_is_dense_at_every_level():
    layout = HashGridLayout.create(2, 16, 16, 100, 100**2, 2)
    assert layout.resolutions[0] == 16 and layout.resolutions[-1] == 100
    assert not any(layout.hashed)
    assert layout.n_rows == sum(r * r for r in layout.resolutions)


def test_encoder_tables_follow_the_box():
    box = torch.tensor([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]])  # V = 8 -> N_max 100, H 10000
    tri = TriPlaneHashEncoder(box, backend="reference")
    assert tri.finest == 100 and tri.max_rows == 10000 and tri.out_dim == 32
    assert tri.table.shape == (3, tri.layout.n_rows, 2)
    assert float(tri.table.detach().abs().max()) <= 1e-4
    grid = GridHashEncoder(box, backend="reference")
    assert grid.max_rows == 30000 and grid.table.shape[0] == 1
    assert any(grid.layout.hashed) and not grid.layout.hashed[0]  # 16^3 = 4096 fits; 100^3 does not


def test_bad_bound_names_the_problem():
    with pytest.raises(ValueError, match="bound"):
        TriPlaneHashEncoder(torch.tensor([[0.0, 0.0, 0.0], [1.0, -1.0, 1.0]]))
