"""Lazy loader and autograd wrapper of the compiled CPU hash-grid kernel (``hash_grid_cpu.cpp``).

Nothing compiles at import: the first CPU lookup builds the extension (about 30 s) into a cache folder
keyed by the source and the torch version, and later processes load it in a fraction of a second.
"""

from __future__ import annotations

import hashlib
import os
import sys
import warnings
from pathlib import Path
from types import ModuleType

import torch

from mute_slam.encoding.layout import HashGridLayout

_SOURCE = Path(__file__).with_name("hash_grid_cpu.cpp")
_module: ModuleType | None = None
_failure: str | None = None


def cache_dir() -> Path:
    """Build folder: ``$MUTE_SLAM_CACHE`` or ``~/.cache/mute_slam``, one sub-folder per source version."""
    root = Path(os.environ.get("MUTE_SLAM_CACHE", Path.home() / ".cache" / "mute_slam"))
    return root / "kernels" / _build_name()


def _build_name() -> str:
    digest = hashlib.sha1(_SOURCE.read_bytes() + torch.__version__.encode()).hexdigest()[:12]
    return f"mute_slam_hash_grid_{digest}"


def load() -> ModuleType | None:
    """The compiled module, or None (and the reason in :func:`failure`) when it cannot be built."""
    global _module, _failure
    if _module is not None or _failure is not None:
        return _module
    if os.environ.get("MUTE_SLAM_NO_CPP"):
        _failure = "disabled by MUTE_SLAM_NO_CPP"
        return None
    try:
        from torch.utils import cpp_extension

        # The ninja that pip installs lives beside the interpreter, which may not be on PATH.
        bin_dir = str(Path(sys.executable).parent)
        if bin_dir not in os.environ.get("PATH", "").split(os.pathsep):
            os.environ["PATH"] = bin_dir + os.pathsep + os.environ.get("PATH", "")
        build = cache_dir()
        build.mkdir(parents=True, exist_ok=True)
        _module = cpp_extension.load(
            name=_build_name(),
            sources=[str(_SOURCE)],
            extra_cflags=["-O3", "-march=native", "-fopenmp"],
            extra_ldflags=["-fopenmp"],
            build_directory=str(build),
            verbose=False,
        )
    except Exception as error:  # noqa: BLE001 - any build failure means "use the fallback"
        _failure = f"{type(error).__name__}: {str(error).strip().splitlines()[-1] if str(error).strip() else ''}"
        _module = None
    return _module


def failure() -> str | None:
    """Why the compiled kernel is unavailable (None when it loaded or was never tried)."""
    return _failure


def available() -> bool:
    return load() is not None


class _HashGridFunction(torch.autograd.Function):
    @staticmethod
    def forward(ctx, table, coords, resolution, offset, size):  # noqa: D102
        ctx.save_for_backward(table, coords, resolution, offset, size)
        return _module.forward(table, coords, resolution, offset, size)

    @staticmethod
    def backward(ctx, grad_out):  # noqa: D102
        table, coords, resolution, offset, size = ctx.saved_tensors
        need_table, need_coords = ctx.needs_input_grad[0], ctx.needs_input_grad[1]
        grad_table, grad_coords = _module.backward(
            grad_out, table, coords, resolution, offset, size, need_table, need_coords
        )
        return (grad_table if need_table else None), (grad_coords if need_coords else None), None, None, None


def encode_cpp(table: torch.Tensor, coords: torch.Tensor, layout: HashGridLayout) -> torch.Tensor:
    """Same contract as :func:`mute_slam.encoding.reference.encode_reference`; CPU float32 only."""
    if load() is None:
        raise RuntimeError(f"the compiled hash-grid kernel is unavailable ({_failure})")
    return _HashGridFunction.apply(table, coords, *layout.level_tensors())
