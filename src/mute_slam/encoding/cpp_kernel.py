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
    @staticmethod
    def forward(ctx, table, coords, resolution, offset, size):  # noqa: D102
        ctx.save_for_backward(table, coords, resolution, offset, size)
        return load().forward(table, coords, resolution, offset, size)

    @staticmethod
    def backward(ctx, grad_out):  # noqa: D102
        table, coords, resolution, offset, size = ctx.saved_tensors
        need_table, need_coords = ctx.needs_input_grad[0], ctx.needs_input_grad[1]
        grad_table, grad_coords = load().backward(
            grad_out, table, coords, resolution, offset, size, need_table, need_coords
        )
        return (grad_table if need_table else None), (grad_coords if need_coords else None), None, None, None


def encode_cpp(table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout) -> torch.Tensor:
    """Same contract as :func:`mute_slam.encoding.reference.encode_reference`; CPU float32 only."""
    if load() is None:
        raise RuntimeError(f"the compiled hash-grid kernel is unavailable ({failure()})")
    return _HashGridFunction.apply(table, coords, *layout.level_tensors())
