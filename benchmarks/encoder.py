"""Encoder speed on CPU: naive reference gather vs grid_sample fast path vs compiled kernel, and Adam.

One sub-map (TSDF + colour tri-plane encoders, paper sizing) over an 8 x 6 x 4 m box; 1600 rays x 40
samples = 64,000 ray-like points (sorted along rays from a camera inside the box), forward + backward
with gradients for the tables and the points (as mapping with poses needs); the compiled kernel also with
row-sparse table gradients (``mapping.sparse_tables``). Adam's step on the whole sub-map: the default and the
fused step on dense gradients, and LazyAdam on the rows those points touch. The tri-plane's per-plane
coordinates (forward + backward) by column index lists against strided views. Run: ``python benchmarks/encoder.py``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

import mute_slam  # noqa: F401 - flushes denormals before any parallel op
from mute_slam.components import TriPlaneHashEncoder
from mute_slam.encoding import cpp_kernel
from mute_slam.map import SubMap
from mute_slam.map.lazy_adam import LazyAdam
from mute_slam.runtime import make_adam

BOX = torch.tensor([[-4.0, -3.0, -2.0], [4.0, 3.0, 2.0]])


def ray_points(n_rays: int, n_samples: int, seed: int = 0) -> torch.Tensor:
    """Points along rays from a camera near the box centre, in ray order (the cache pattern of SLAM)."""
    g = torch.Generator().manual_seed(seed)
    directions = torch.nn.functional.normalize(
        torch.cat([(torch.rand(n_rays, 2, generator=g) - 0.5) * 1.2, torch.ones(n_rays, 1)], 1), dim=1
    )
    depth = 1.0 + 1.5 * torch.rand(n_rays, 1, generator=g)
    t = torch.linspace(0.0, 1.2, n_samples)[None, :] * depth
    return (torch.tensor([0.3, -0.2, -1.5]) + t[..., None] * directions[:, None, :]).reshape(-1, 3)


def time_ms(fn, reps: int, warmup: int = 2) -> float:
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(reps):
        start = time.perf_counter()
        fn()
        samples.append((time.perf_counter() - start) * 1e3)
    return statistics.median(samples)


def encoder_step(submap: SubMap, points: torch.Tensor):
    def run():
        x = points.clone().requires_grad_()
        loss = sum(features.square().sum() for features in submap.encode(x))
        submap.zero_grad(set_to_none=True)
        loss.backward()

    return run


def _index_list_planes(_, u: torch.Tensor) -> torch.Tensor:
    """The tri-plane's coordinates by column index lists, as before 2026-12-25 (the same values)."""
    return torch.stack([u[:, list(axes)] for axes in ((0, 1), (0, 2), (1, 2))], dim=1)


def plane_step(planes, u: torch.Tensor, grad: torch.Tensor):
    def run():
        x = u.clone().requires_grad_()
        planes(None, x).backward(grad)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=7)
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: all cores)")
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    points = ray_points(1600, 40)
    rows = []
    for backend, label in (("reference", "naive reference gather"), ("torch", "pure-PyTorch grid_sample"),
                           ("cpp", "compiled C++/OpenMP")):
        if backend == "cpp" and not cpp_kernel.available():
            print(f"compiled kernel unavailable: {cpp_kernel.failure()}")
            continue
        torch.manual_seed(0)
        submap = SubMap(BOX, lambda bound: TriPlaneHashEncoder(bound, backend=backend))
        reps = max(3, args.reps // 2) if backend == "reference" else args.reps
        rows.append((f"encoder fwd+bwd, {label}", time_ms(encoder_step(submap, points), reps)))
        if backend == "cpp":
            submap.tsdf_encoder.sparse_grad = submap.color_encoder.sparse_grad = True
            rows.append(("encoder fwd+bwd, compiled, row-sparse", time_ms(encoder_step(submap, points), reps)))
            encoder_step(submap, points)()
            sparse_grads = [p.grad for p in submap.parameters()]

    params = list(SubMap(BOX, TriPlaneHashEncoder).parameters())
    for p in params:
        p.grad = torch.randn_like(p) * 1e-3
    n_params = sum(p.numel() for p in params)
    default = torch.optim.Adam(params, lr=5e-3)
    fused = make_adam(params, lr=5e-3)
    adam_rows = [("Adam step, default (for-loop)", time_ms(default.step, args.reps)),
                 ("Adam step, fused", time_ms(fused.step, args.reps))]
    if cpp_kernel.available():
        for p, grad in zip(params, sparse_grads):
            p.grad = grad
        touched = sum(g._nnz() for g in sparse_grads) / sum(p.shape[0] * p.shape[1] for p in params)
        lazy = make_adam(params, LazyAdam, lr=5e-3)
        adam_rows.append((f"Adam step, lazy ({100 * touched:.0f} % rows)", time_ms(lazy.step, args.reps)))

    u = torch.rand(points.shape[0], 3)
    grad = torch.rand(points.shape[0], 3, 2)
    plane_rows = [(f"plane coordinates fwd+bwd, {label}", time_ms(plane_step(planes, u, grad), args.reps))
                  for label, planes in (("column index lists", _index_list_planes),
                                        ("strided views (shipped)", TriPlaneHashEncoder.grid_coordinates))]

    print(f"threads {torch.get_num_threads()}, points {points.shape[0]}, sub-map parameters {n_params / 1e6:.2f} M")
    naive = rows[0][1]
    print(f"{'variant':<46} {'median ms':>10} {'vs naive':>9}")
    for name, ms in rows:
        print(f"{name:<46} {ms:>10.1f} {naive / ms:>8.1f}x")
    for name, ms in adam_rows:
        print(f"{name:<46} {ms:>10.1f} {adam_rows[0][1] / ms:>8.1f}x (vs default)")
    for name, ms in plane_rows:
        print(f"{name:<46} {ms:>10.2f} {plane_rows[0][1] / ms:>8.1f}x (vs index lists)")
    compiled = [ms for name, ms in rows if "compiled" in name]
    if compiled:
        print(f"speedup compiled vs naive: {naive / compiled[0]:.1f}x")


if __name__ == "__main__":
    main()
