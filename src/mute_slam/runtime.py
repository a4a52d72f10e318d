"""Process-wide CPU settings that the hot path depends on (see benchmarks/encoder.py for their effect)."""

from __future__ import annotations

from typing import Iterable

import torch


def configure_cpu() -> None:
    """Flush denormals to zero (volume rendering underflows into them and they cost ~2x on CPU)."""
    torch.set_flush_denormal(True)


def make_adam(params: Iterable, **kwargs) -> torch.optim.Adam:
    """``torch.optim.Adam`` with the fused step where every parameter is on CPU (about 6x faster there).

    ``params`` may be tensors or param-group dicts; groups added later keep the same implementation.
    """
    params = list(params)
    tensors = [p for group in params for p in (group["params"] if isinstance(group, dict) else [group])]
    on_cpu = bool(tensors) and all(t.device.type == "cpu" for t in tensors)
    return torch.optim.Adam(params, fused=on_cpu or None, **kwargs)
