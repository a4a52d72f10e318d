"""Multi-resolution hash grids: layout, backends (compiled CPU kernel, grid_sample, reference)."""

from mute_slam.encoding.backends import BACKENDS, Backend, hash_grid_encode, hash_grid_encode_tables, resolve_backend
from mute_slam.encoding.layout import HashGridLayout, finest_resolution, table_size

__all__ = ["BACKENDS", "Backend", "HashGridLayout", "finest_resolution", "hash_grid_encode", "hash_grid_encode_tables",
           "resolve_backend", "table_size"]
