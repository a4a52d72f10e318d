"""Autograd wrapper of the compiled CPU hash-grid kernel (``hash_grid_cpu.cpp``), built on first use."""

from __future__ import annotations

import weakref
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


# Per table (by id), the all-zero gradient the row-sparse backward adds into and zeros again (see
# hash_grid_cpu.cpp's RowSparse): kept between calls, so no call fills a whole table; it goes with its table.
_scratch: dict[int, tuple[weakref.ref, torch.Tensor]] = {}


def _scratch_for(table: torch.Tensor) -> torch.Tensor:
    key = id(table)
    held = _scratch.get(key)
    if held is None or held[0]() is not table:
        gone = lambda _ref, key=key: _scratch.pop(key, None)  # noqa: E731
        held = _scratch[key] = (weakref.ref(table, gone), torch.zeros_like(table, memory_format=torch.contiguous_format))
    return held[1]


class _HashGridFunction(torch.autograd.Function):
    """Features of one or two tables per sub-map at the same coordinates (one corner pass for all), for one
    sub-map or for several, each point read with its ``owner``'s layout and tables (an empty ``owner``: one
    sub-map); with ``sparse`` (one sub-map) the tables' gradients are row-sparse COO tensors of the rows the
    points touched."""

    @staticmethod
    def forward(ctx, coords, owner, sparse, resolution, offset, size, *tables):  # noqa: D102
        ctx.save_for_backward(coords, owner, resolution, offset, size)
        ctx.sparse = sparse
        # The tables are kept without autograd's version check: a tracker running beside the mapper reads
        # them while the mapper's Adam updates them in place (the paper's design), and its backward pass only
        # needs the rows as they are then.
        ctx.tables = tables
        return tuple(load().forward(list(tables), coords, owner, resolution, offset, size))

    @staticmethod
    def backward(ctx, *grad_outs):  # noqa: D102
        coords, owner, resolution, offset, size = ctx.saved_tensors
        tables = ctx.tables
        need_coords, need_tables = ctx.needs_input_grad[0], list(ctx.needs_input_grad[6:])
        scratch = ([_scratch_for(t) if need else torch.empty(0) for t, need in zip(tables, need_tables)]
                   if ctx.sparse and any(need_tables) else [])
        *grad_tables, grad_coords, indices = load().backward(
            list(grad_outs), list(tables), coords, owner, resolution, offset, size, need_tables, need_coords,
            scratch)
        if ctx.sparse:  # the kernel lists each touched row once, in order: already coalesced
            grad_tables = [torch.sparse_coo_tensor(indices, g, tables[0].shape, is_coalesced=True,
                                                   check_invariants=False) if need else None
                           for g, need in zip(grad_tables, need_tables)]
        return ((grad_coords if need_coords else None), None, None, None, None, None,
                *(g if need else None for g, need in zip(grad_tables, need_tables)))


_NO_OWNER = torch.empty(0, dtype=torch.int64)


def _check_loaded() -> None:
    if load() is None:
        raise RuntimeError(f"the compiled hash-grid kernel is unavailable ({failure()})")


def encode_cpp(table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout, sparse: bool = False) -> torch.Tensor:
    """Same contract as :func:`mute_slam.encoding.reference.encode_reference`; CPU float32 only. ``sparse``: the
    table's gradient is row-sparse (see :class:`_HashGridFunction`)."""
    return encode_cpp_tables([table], coords, layout, sparse)[0]


def encode_cpp_tables(tables: list[torch.Tensor], coords: torch.Tensor, layout: HashGridLayout,
                      sparse: bool = False) -> list[torch.Tensor]:
    """:func:`encode_cpp` of one or two tables of ``layout`` at the same ``coords``, in one kernel pass."""
    _check_loaded()
    return list(_HashGridFunction.apply(coords, _NO_OWNER, sparse, *layout.level_tensors(), *tables))


def encode_cpp_owned(tables: list[list[torch.Tensor]], layouts: list[HashGridLayout], coords: torch.Tensor,
                     owner: torch.Tensor) -> list[torch.Tensor]:
    """Features of points owned by different sub-maps in one kernel pass: point n is read from the tables
    ``tables[owner[n]]`` (one or two per sub-map, the same count for all) of layout ``layouts[owner[n]]``, at
    ``coords`` (N, P, D) normalised to its owner's box; an owner of -1 gives zeros. Returns one (N, L * F) tensor
    per table of a sub-map, with dense table gradients. All layouts must share P, D, F and the level count."""
    _check_loaded()
    levels = [torch.stack(parts) for parts in zip(*(layout.level_tensors() for layout in layouts))]
    return list(_HashGridFunction.apply(coords, owner, False, *levels, *(t for group in tables for t in group)))


def route(points: list[torch.Tensor], bounds: torch.Tensor) -> torch.Tensor:
    """(N,) int64 index of the first box in ``bounds`` (K, 2, 3) that contains each point, -1 for none; box k
    tests ``points[k]`` (N, 3), the points in its own frame. Closed boxes, NaN outside, as
    :meth:`mute_slam.map.MultiMap.route`'s comparisons in PyTorch; CPU float32 only."""
    _check_loaded()
    return load().route([p.detach().contiguous() for p in points], bounds.contiguous())
