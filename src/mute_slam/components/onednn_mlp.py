"""A ReLU MLP's forward and backward pass through oneDNN's linear on CPU.

PyTorch's CPU ``addmm``/``mm`` go to MKL, which on this project's AMD CPUs runs the decoders' tall, narrow
products ((N, 32) x (32, 32)) 2.5-3x slower than oneDNN's linear when timed alone (80,000 rows, 2 threads:
2.35 against 0.73 ms). So the layers call oneDNN directly: the forward product with the ReLU fused (and the
bias added without addmm's copy), and the backward pass's input gradient; the weight gradient (a reduction over
the N points) stays with MKL, where oneDNN would need both operands transposed. In a whole forward + backward
pass the decoders run 1.1-1.2x faster (``benchmarks/decoders.py``). But oneDNN builds and caches a primitive
per row count (300 distinct counts of about 70,000 rows: 5.6 against 2.5 ms a call and 2.4 GB more peak
memory), and a run's batches vary in size, so ``MLPDecoder.onednn`` is off until the row counts are bucketed.
"""

from __future__ import annotations

import functools

import torch


@functools.cache
def available() -> bool:
    """Whether this PyTorch build has oneDNN's fused linear (an internal op of the CPU build; absent elsewhere)."""
    try:
        op = torch.ops.mkldnn._linear_pointwise
        out = op(torch.ones(2, 3), torch.ones(4, 3), torch.zeros(4), "relu", [], "")
    except (AttributeError, RuntimeError):
        return False
    return torch.backends.mkldnn.is_available() and bool(torch.equal(out, torch.full((2, 4), 3.0)))


def usable(x: torch.Tensor) -> bool:
    """Whether :func:`mlp` can take ``x``: float32 on the CPU, oneDNN present."""
    return x.device.type == "cpu" and x.dtype == torch.float32 and available()


def mlp(x: torch.Tensor, weights: list[torch.Tensor], biases: list[torch.Tensor]) -> torch.Tensor:
    """``Linear, ReLU, ..., Linear`` (no activation after the last) of ``x`` (N, in), differentiable in ``x``
    and in every weight and bias, as ``nn.Sequential`` of the same layers gives to rounding."""
    x = x.contiguous()
    if torch.is_grad_enabled() and any(t.requires_grad for t in (x, *weights, *biases)):
        return _MLPFunction.apply(x, len(weights), *weights, *biases)
    return _layers(x, weights, biases)  # no backward pass: each layer's input is freed as the next is computed


def _linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None, relu: bool) -> torch.Tensor:
    return torch.ops.mkldnn._linear_pointwise(x, weight, bias, "relu" if relu else "none", [], "")


def _layers(x: torch.Tensor, weights, biases, inputs: list[torch.Tensor] | None = None) -> torch.Tensor:
    """The forward pass; ``inputs`` collects the hidden layers' inputs for the backward pass."""
    for k, (weight, bias) in enumerate(zip(weights, biases)):
        if inputs is not None and k:
            inputs.append(x)
        x = _linear(x, weight.contiguous(), bias, relu=k < len(weights) - 1)
    return x


class _MLPFunction(torch.autograd.Function):
    """Saves each layer's input (the ReLU outputs: ReLU's backward needs only where they are positive)."""

    @staticmethod
    def forward(ctx, x, n_layers, *params):  # noqa: D102
        weights, biases = params[:n_layers], params[n_layers:]
        inputs = [x]
        out = _layers(x, weights, biases, inputs)
        ctx.save_for_backward(*inputs, *weights)
        ctx.n_layers = n_layers
        return out

    @staticmethod
    def backward(ctx, grad):  # noqa: D102
        n = ctx.n_layers
        saved = ctx.saved_tensors
        inputs, weights = saved[:n], saved[n:]
        needs = ctx.needs_input_grad
        grad_weights, grad_biases = [None] * n, [None] * n
        grad = grad.contiguous()
        for k in range(n - 1, -1, -1):
            if needs[2 + k]:
                grad_weights[k] = grad.t().mm(inputs[k])
            if needs[2 + n + k]:
                grad_biases[k] = grad.sum(0)
            if k == 0 and not needs[0]:
                grad = None
                break
            grad = _linear(grad, weights[k].t().contiguous(), None, relu=False)
            if k > 0:
                grad = torch.ops.aten.threshold_backward(grad, inputs[k], 0.0)
        return (grad, None, *grad_weights, *grad_biases)
