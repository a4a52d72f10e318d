"""Autograd wrapper of the compiled CPU hash-grid kernel (``hash_grid_cpu.cpp``), built on first use."""

from __future__ import annotations

from pathlib import Path

import torch

from mute_slam import native
from mute_slam.encoding.layout import HashGridLayout

_SOURCE = Path(__file__).with_name("hash_grid_cpu.cpp")


def load():
    """The compiled module, or None (the reason in :func:`failure`) when it cannot be built."""
    return native.load_extension(_SOURCE)


def failure() -> str | None:
    return native.failure(_SOURCE)


def available() -> bool:
    return load() is not None


class _HashGridFunction(torch.autograd.Function):
    """Features of one or more tables of one layout at the same coordinates (one corner pass for all)."""

    @staticmethod
    def forward(ctx, coords, resolution, offset, size, *tables):  # noqa: D102
        ctx.save_for_backward(coords, resolution, offset, size)
        # The tables are kept without autograd's version check: a tracker running beside the mapper reads
        # them while the mapper's Adam updates them in place (the paper's design), and its backward pass only
        # needs the rows as they are then.
        ctx.tables = tables
        return tuple(load().forward(list(tables), coords, resolution, offset, size))

    @staticmethod
    def backward(ctx, *grad_outs):  # noqa: D102
        coords, resolution, offset, size = ctx.saved_tensors
        tables = ctx.tables
        need_coords, need_tables = ctx.needs_input_grad[0], list(ctx.needs_input_grad[4:])
        *grad_tables, grad_coords = load().backward(list(grad_outs), list(tables), coords, resolution, offset, size,
                                                    need_tables, need_coords)
        return ((grad_coords if need_coords else None), None, None, None,
                *(g if need else None for g, need in zip(grad_tables, need_tables)))


def encode_cpp(table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout) -> torch.Tensor:
    """Same contract as :func:`mute_slam.encoding.reference.encode_reference`; CPU float32 only."""
    return encode_cpp_tables([table], coords, layout)[0]


def encode_cpp_tables(tables: list[torch.Tensor], coords: torch.Tensor, layout: HashGridLayout) -> list[torch.Tensor]:
    """:func:`encode_cpp` of one or two tables of ``layout`` at the same ``coords``, in one kernel pass."""
    if load() is None:
        raise RuntimeError(f"the compiled hash-grid kernel is unavailable ({failure()})")
    return list(_HashGridFunction.apply(coords, *layout.level_tensors(), *tables))
