"""The cost of a batch spread over several sub-maps: MultiMap.encode forward + backward, one sub-map against
three, sorted by owner with each sub-map's run encoded on its own and written back to its rows (the default)
and in one kernel pass over all three (``MultiMap.one_pass``).

80,000 points (a mapping iteration: 2000 rays x 40 samples) in one 4.5 x 3 x 3 m sub-map, or spread over three
such boxes shifted by 1.5 m (60 / 20 / 20 %), encoded for TSDF and colour, decoded, and differentiated for the
tables and the points. The variants are timed in turn, ``--reps`` rounds, medians reported. The synthetic
apartment's batches span two or three sub-maps once the map covers it. Run:
``python benchmarks/multimap_encode.py --threads 2``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.components import TriPlaneHashEncoder
from mute_slam.components.decoders import ColorDecoder, TSDFDecoder
from mute_slam.map import MultiMap


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=15)
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: all cores)")
    parser.add_argument("--points", type=int, default=80_000)
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)

    def multimap(lows: list[float]) -> MultiMap:
        multi = MultiMap(TriPlaneHashEncoder)
        for low in lows:
            multi.add_submap(torch.tensor([[low, 0.0, 0.0], [low + 4.5, 3.0, 3.0]]))
        return multi

    x = torch.rand(args.points, 3, generator=torch.Generator().manual_seed(0)) * torch.tensor([4.5, 3.0, 3.0])
    spread = x * torch.tensor([7.5 / 4.5, 1.0, 1.0])
    one, three = multimap([0.0]), multimap([0.0, 1.5, 3.0])
    tsdf_decoder, color_decoder = TSDFDecoder(one.feature_dim), ColorDecoder(one.feature_dim)

    def step(multi: MultiMap, points: torch.Tensor, one_pass: bool = False):
        def run():
            multi.one_pass = one_pass
            multi.zero_grad(set_to_none=True)
            p = points.clone().requires_grad_()
            tsdf, color, _ = multi.encode(p)
            (tsdf_decoder(tsdf).sum() + color_decoder(color).sum()).backward()
        return run

    variants = {
        "1 sub-map": step(one, x),
        "3 sub-maps, sorted runs (default)": step(three, spread),
        "3 sub-maps, one kernel pass (one_pass)": step(three, spread, one_pass=True),
    }
    times: dict[str, list[float]] = {name: [] for name in variants}
    for run in variants.values():
        run()
    for _ in range(args.reps):
        for name, run in variants.items():
            start = time.perf_counter()
            run()
            times[name].append((time.perf_counter() - start) * 1e3)
    shares = torch.bincount(three.route(spread)).tolist()
    print(f"{args.points} points, {torch.get_num_threads()} threads, {args.reps} rounds; three sub-maps own "
          f"{', '.join(str(s) for s in shares)} points")
    print(f"{'variant':46s} {'median ms':>10s} {'min ms':>8s}")
    for name, samples in times.items():
        print(f"{name:46s} {statistics.median(samples):10.1f} {min(samples):8.1f}")


if __name__ == "__main__":
    main()
