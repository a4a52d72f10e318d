"""The compiled hash-grid kernel of another git revision against the current one, in one process.

One sub-map's TSDF and colour tri-plane tables (paper sizing, 8 x 6 x 4 m box) at ray-like points, forward
and backward as tracking needs it (point gradient only) and as mapping does (table and point gradients; table
gradients only where poses are fixed).
Kernels before the one-pass change (06cb448 and older) encode the two tables in two calls. The two kernels are
timed in turn, call by call; every case's features and gradients are compared.
Run: ``python benchmarks/kernel_versions.py [--rev 06cb448] [--rays 1000]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam import native
from mute_slam.components import TriPlaneHashEncoder
from mute_slam.encoding import cpp_kernel

from encoder import BOX, ray_points

REPO = Path(__file__).resolve().parents[1]
NO_OWNER = torch.empty(0, dtype=torch.int64)
SOURCE = "src/mute_slam/encoding/hash_grid_cpu.cpp"


def old_kernel(rev: str):
    text = subprocess.run(["git", "show", f"{rev}:{SOURCE}"], cwd=REPO, capture_output=True, text=True, check=True)
    path = Path(tempfile.mkdtemp()) / "hash_grid_cpu_old.cpp"
    path.write_text(text.stdout)
    module = native.load_extension(path)
    if module is None:
        raise SystemExit(f"cannot build the kernel of {rev}: {native.failure(path)}")
    return module


def alternating(functions, reps: int, warmup: int = 2) -> list[float]:
    """Median milliseconds of each function, timed in turn (A B A B ...), so that the VM's drift falls on all."""
    for function in functions * warmup:
        function()
    samples = [[] for _ in functions]
    for _ in range(reps):
        for function, times in zip(functions, samples):
            start = time.perf_counter()
            function()
            times.append((time.perf_counter() - start) * 1e3)
    return [statistics.median(times) for times in samples]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="06cb448", help="the revision to compare with (default 06cb448)")
    parser.add_argument("--rays", type=int, default=1000, help="rays x 40 samples (default 1000)")
    parser.add_argument("--reps", type=int, default=9)
    args = parser.parse_args()
    old, new = old_kernel(args.rev), cpp_kernel.load()
    torch.manual_seed(0)
    encoder = TriPlaneHashEncoder(BOX, backend="cpp", init_scale=0.1)
    layout = encoder.layout
    levels = layout.level_tensors()
    tables = [encoder.table.detach().clone(), encoder.table.detach().clone().uniform_(-0.1, 0.1)]
    coords = encoder.grid_coordinates(encoder.normalise(ray_points(args.rays, 40))).contiguous()
    grads = [torch.randn(coords.shape[0], layout.out_dim) for _ in tables]

    def arity(function) -> int:
        return (function.__doc__ or "").split("->")[0].count("arg")

    def step(module, need_tables: bool, need_points: bool = True):
        if "one or two tables" not in (module.forward.__doc__ or ""):  # kernels before 2026-12-15: a table a call
            outs = [module.forward(t, coords, *levels) for t in tables]
            back = [module.backward(g, t, coords, *levels, need_tables, need_points) for g, t in zip(grads, tables)]
            return outs, [b[0] for b in back], sum(b[1] for b in back) if need_points else None
        owner = [NO_OWNER] if arity(module.forward) == 6 else []  # an owner per point since 2026-12-18
        scratch = [[]] if arity(module.backward) >= 9 else []  # row-sparse scratch since 2026-12-17
        outs = module.forward(tables, coords, *owner, *levels)
        *table_grads, coord_grad = module.backward(grads, tables, coords, *owner, *levels, [need_tables] * 2,
                                                   need_points, *scratch)[:3]
        return outs, table_grads, coord_grad

    print(f"threads {torch.get_num_threads()}, {coords.shape[0]} points, two tables of {tables[0].numel() / 1e6:.2f} M")
    print(f"{'case':<44} {args.rev + ' ms':>12} {'current ms':>12} {'speed-up':>9}")
    cases = (("tracking (point gradient)", False, True), ("mapping (table + point gradients)", True, True),
             ("mapping, fixed poses (table gradient)", True, False))
    for label, need, points in cases:
        before, after = alternating([lambda: step(old, need, points), lambda: step(new, need, points)], args.reps)
        print(f"{label:<44} {before:>12.1f} {after:>12.1f} {before / after:>8.2f}x")
    for label, need, points in cases:
        (o_out, o_tab, o_pts), (n_out, n_tab, n_pts) = step(old, need, points), step(new, need, points)
        same = all(torch.equal(a, b) for a, b in zip(o_out, n_out))
        if need:
            same = same and all(torch.equal(a, b) for a, b in zip(o_tab, n_tab))
        line = f"{label}: features{' and table gradients' if need else ''} identical: {same}"
        if points:
            line += f"; point gradient max relative difference {float((o_pts - n_pts).abs().max() / o_pts.abs().max()):.1e}"
        print(line)


if __name__ == "__main__":
    main()
