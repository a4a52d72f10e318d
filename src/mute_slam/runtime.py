"""Process-wide CPU settings that the hot path depends on (see benchmarks/encoder.py for their effect)."""

from __future__ import annotations

import contextlib
from typing import Iterable

import torch

_flushing = False


def configure_cpu() -> None:
    """Flush denormals to zero (volume rendering underflows into them and they cost ~2x on CPU)."""
    global _flushing
    _flushing = bool(torch.set_flush_denormal(True))


@contextlib.contextmanager
def ieee_denormals():
    """Plain IEEE arithmetic for code that breaks under flush-to-zero (scipy's cKDTree segfaults building a
    tree of 200k mesh samples with it on)."""
    torch.set_flush_denormal(False)
    try:
        yield
    finally:
        torch.set_flush_denormal(_flushing)


def make_adam(params: Iterable, adam: type[torch.optim.Adam] = torch.optim.Adam, **kwargs) -> torch.optim.Adam:
    """``adam`` (``torch.optim.Adam`` or a subclass) with the fused step where every parameter is on CPU (about 6x
    faster there).

    ``params`` may be tensors or param-group dicts; groups added later keep the same implementation.
    """
    params = list(params)
    tensors = [p for group in params for p in (group["params"] if isinstance(group, dict) else [group])]
    on_cpu = bool(tensors) and all(t.device.type == "cpu" for t in tensors)
    return adam(params, fused=on_cpu or None, **kwargs)
