"""Choice of hash-grid backend: compiled CPU kernel, grid_sample fast path, or the naive reference."""

from __future__ import annotations

import warnings
from typing import Literal

import torch

from mute_slam.encoding import cpp_kernel
from mute_slam.encoding.grid_sample_path import encode_grid_sample
from mute_slam.encoding.layout import HashGridLayout
from mute_slam.encoding.reference import encode_reference
from mute_slam.errors import DataError

Backend = Literal["auto", "cpp", "torch", "reference"]
BACKENDS = ("auto", "cpp", "torch", "reference")
_warned = False


def resolve_backend(backend: str, device: torch.device) -> str:
    """The concrete backend for ``device``: ``auto`` is the compiled kernel on CPU when it builds."""
    global _warned
    if backend not in BACKENDS:
        raise DataError(f"unknown encoder backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if backend == "cpp" and device.type != "cpu":
        raise DataError(f"encoder backend 'cpp' runs on CPU tensors only, got device {device}")
    if backend != "auto":
        return backend
    if device.type != "cpu":
        return "torch"
    if cpp_kernel.available():
        return "cpp"
    if not _warned:
        warnings.warn(
            f"mute-slam: compiled CPU hash-grid kernel unavailable ({cpp_kernel.failure()}); "
            "using the pure-PyTorch grid_sample path (about 2x slower)",
            RuntimeWarning,
            stacklevel=3,
        )
        _warned = True
    return "torch"


def hash_grid_encode(
    table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout, backend: str = "auto"
) -> torch.Tensor:
    """Features (N, L * F) of normalised coordinates (N, P, D) from a (P, E, F) table."""
    return hash_grid_encode_tables([table], coords, layout, backend)[0]


def hash_grid_encode_tables(
    tables: list[torch.Tensor], coords: torch.Tensor, layout: HashGridLayout, backend: str = "auto",
    sparse_grad: bool = False,
) -> list[torch.Tensor]:
    """:func:`hash_grid_encode` of several tables of one layout at the same coordinates; the compiled kernel
    computes the corners once for all of them (a sub-map's TSDF and colour tables). ``sparse_grad``: the compiled
    kernel gives row-sparse table gradients (the other backends dense ones)."""
    chosen = resolve_backend(backend, tables[0].device)
    if chosen == "cpp" and all(t.dtype == torch.float32 for t in tables):
        return cpp_kernel.encode_cpp_tables(tables, coords, layout, sparse_grad)
    if chosen == "reference":
        return [encode_reference(t, coords, layout) for t in tables]
    return [encode_grid_sample(t, coords, layout) for t in tables]
