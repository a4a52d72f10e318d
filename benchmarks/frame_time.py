"""Seconds per frame of MUTE-SLAM at the paper's Replica budgets, on the synthetic room (CPU).

Tracking 10 iterations x 1000 rays every frame, mapping 10 x 2000 rays every 5 frames, 32 + 8 samples per
ray; the first frame's initialisation is timed separately. Run: ``python benchmarks/frame_time.py``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.components import TSDFRenderer
from mute_slam.data import SyntheticDataset
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.system import MuteSLAM


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=26, help="frames after the first (default 26)")
    args = parser.parse_args()
    data = SyntheticDataset("room", frames=args.frames + 1, width=320, height=240)
    system = MuteSLAM(
        renderer=TSDFRenderer(n_stratified=32, n_surface=8, beta=25.0),
        tracking=TrackingConfig(iters=10, rays=1000),
        mapping=MappingConfig(every=5, iters=10, rays=2000, first_iters=100),
        bundle_adjustment=BundleAdjustmentConfig(enabled=False),
    )
    start = time.perf_counter()
    system.step(data[0])
    first = time.perf_counter() - start
    times, mapped = [], []
    for index in range(1, len(data)):
        start = time.perf_counter()
        system.step(data[index])
        times.append(time.perf_counter() - start)
        mapped.append(index % 5 == 0)
    tracking_only = [t for t, m in zip(times, mapped) if not m]
    with_mapping = [t for t, m in zip(times, mapped) if m]
    print(f"threads {torch.get_num_threads()}, 320x240, tracking 10 x 1000 rays, mapping 10 x 2000 rays every 5 frames")
    print(f"first frame (100 mapping iterations): {first:.2f} s")
    print(f"tracking-only frame (median): {statistics.median(tracking_only):.3f} s")
    print(f"tracking + mapping frame (median): {statistics.median(with_mapping):.3f} s")
    print(f"mean seconds per frame over {len(times)} frames: {statistics.mean(times):.3f}")


if __name__ == "__main__":
    main()
