"""The two decoders' forward + backward pass, through oneDNN and through PyTorch's modules (MKL), side by side.

Shapes of a frame's batches: tracking's (2,000 rays x 24 samples, the TSDF decoder, gradients for the points
only) and mapping's (2,000 rays x 40 samples, both decoders, gradients for the points and the weights).
Median milliseconds over ``--repeats`` calls, the variants alternating; the values' largest difference too.

    python benchmarks/decoders.py --threads 2
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.components import ColorDecoder, MLPDecoder, TSDFDecoder

CASES = {  # name: (points, decoders, weight gradients)
    "tracking, 48,000 points, TSDF": (48_000, ("tsdf",), False),
    "mapping, 80,000 points, TSDF + colour": (80_000, ("tsdf", "color"), True),
}


def step(decoders: list[MLPDecoder], x: torch.Tensor, grads: list[torch.Tensor]) -> list[torch.Tensor]:
    """Forward and backward; the outputs and the gradients of the features and weights."""
    x.grad = None
    for decoder in decoders:
        decoder.zero_grad(set_to_none=True)
    outs = [decoder(x) for decoder in decoders]
    torch.autograd.backward(outs, grads)
    return [*outs, x.grad, *(p.grad for d in decoders for p in d.parameters() if p.grad is not None)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=torch.get_num_threads())
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"{args.threads} threads, median of {args.repeats} calls (ms)")
    print(f"{'':40s}{'oneDNN':>10s}{'MKL':>10s}{'ratio':>8s}{'max |diff|':>12s}")
    for name, (n, parts, weight_grads) in CASES.items():
        torch.manual_seed(0)
        decoders = [TSDFDecoder(32) if part == "tsdf" else ColorDecoder(32) for part in parts]
        for p in (p for d in decoders for p in d.parameters()):
            p.requires_grad_(weight_grads)
        x = torch.randn(n, 32, requires_grad=True)
        grads = [torch.randn(n, d.out_dim) for d in decoders]
        times: dict[bool, list[float]] = {True: [], False: []}
        values = {}
        for _ in range(args.repeats):
            for onednn in (True, False):
                MLPDecoder.onednn = onednn
                start = time.perf_counter()
                values[onednn] = step(decoders, x, grads)
                times[onednn].append(1000 * (time.perf_counter() - start))
        MLPDecoder.onednn = False
        diff = max(float((a - b).detach().abs().max()) for a, b in zip(values[True], values[False]))
        fast, slow = (statistics.median(times[k]) for k in (True, False))
        print(f"{name:40s}{fast:10.2f}{slow:10.2f}{slow / fast:7.2f}x{diff:12.1e}")


if __name__ == "__main__":
    main()
