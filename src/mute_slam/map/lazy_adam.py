"""Adam that updates only the rows a row-sparse gradient names (lazy Adam), and dense gradients as Adam does."""

from __future__ import annotations

import math
from pathlib import Path

import torch

from mute_slam import native

_SOURCE = Path(__file__).with_name("lazy_adam_cpu.cpp")


def load_kernel():
    """The compiled row step (built on first use, about 20 s), or None: the PyTorch step then does the same."""
    return native.load_extension(_SOURCE)


class LazyAdam(torch.optim.Adam):
    """``torch.optim.Adam`` that also takes sparse COO gradients (a hash table's rows that a batch touched).

    A dense gradient gets Adam's own step (fused on CPU when asked). A sparse one updates the moments and values
    of its rows only, with Adam's formula and bias correction by the parameter's step count; the other rows keep
    their moments and values, where dense Adam would go on moving them on their decaying first moment (the lazy
    Adam of TensorFlow and of ``torch.optim.SparseAdam``). A row that every step touches gets dense Adam's update
    (to float rounding). The state has Adam's keys, so checkpoints load into either.
    """

    @torch.no_grad()
    def step(self, closure=None):  # noqa: D102
        loss = None
        if closure is not None:
            with torch.enable_grad():
                loss = closure()
        sparse = [(group, p) for group in self.param_groups for p in group["params"]
                  if p.grad is not None and p.grad.is_sparse]
        grads = [p.grad for _, p in sparse]
        for _, p in sparse:  # Adam's own step skips parameters without a gradient
            p.grad = None
        try:
            super().step()
        finally:
            for (_, p), grad in zip(sparse, grads):
                p.grad = grad
        for (group, p), grad in zip(sparse, grads):
            self._lazy_step(group, p, grad)
        return loss

    def _lazy_step(self, group: dict, p: torch.Tensor, grad: torch.Tensor) -> None:
        if group["amsgrad"] or group["weight_decay"] or group["maximize"]:
            raise ValueError("LazyAdam's sparse step supports neither amsgrad, weight_decay nor maximize")
        state = self.state[p]
        if not state:  # as Adam initialises it (a float32 scalar step where fused)
            state["step"] = torch.zeros((), dtype=torch.float32, device=p.device)
            state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
            state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)
        rows, values = _rows(grad, p.shape)
        if len(rows) > 1 and not bool((rows[1:] > rows[:-1]).all()):
            # Duplicate rows (several lookups in one step; autograd concatenates their gradients). A lone kernel
            # gradient lists its rows once and in order, but autograd's accumulation drops its coalesced flag, so
            # this test stands in for coalesce()'s sort.
            rows, values = _rows(grad.coalesce(), p.shape)
        flat = [t.view(-1, values.shape[1]) for t in (p, state["exp_avg"], state["exp_avg_sq"])]
        state["step"] += 1
        step = float(state["step"])
        beta1, beta2 = group["betas"]
        kernel = load_kernel() if p.device.type == "cpu" and p.dtype == torch.float32 else None
        if kernel is not None:
            kernel.step(*flat, rows, values.contiguous(), group["lr"], beta1, beta2, group["eps"], step)
            return
        exp_avg = flat[1].index_select(0, rows).lerp_(values, 1 - beta1)
        exp_avg_sq = flat[2].index_select(0, rows).mul_(beta2).addcmul_(values, values, value=1 - beta2)
        denom = (exp_avg_sq.sqrt() / math.sqrt(1 - beta2**step)).add_(group["eps"])
        param = flat[0].index_select(0, rows).addcdiv_(exp_avg, denom, value=-group["lr"] / (1 - beta1**step))
        flat[1].index_copy_(0, rows, exp_avg)
        flat[2].index_copy_(0, rows, exp_avg_sq)
        flat[0].index_copy_(0, rows, param)


def _rows(grad: torch.Tensor, shape: torch.Size) -> tuple[torch.Tensor, torch.Tensor]:
    """Flat row indices over ``grad``'s sparse dimensions (nnz,) and its values, one row each (nnz, -1)."""
    indices = grad._indices()
    rows = torch.zeros(grad._nnz(), dtype=torch.long, device=grad.device)
    for d in range(grad.sparse_dim()):
        rows = rows * shape[d] + indices[d]
    return rows, grad._values().reshape(len(rows), -1)
