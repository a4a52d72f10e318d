"""Per-frame error of depth odometry against the ground truth, for colour-term weights side by side.

Every ``--keyframe-every``-th frame is a keyframe at its ground-truth pose; each frame after it is registered to
it from a guess made of the ground-truth poses (``--guess velocity``: the constant-velocity extrapolation of the two
before, as tracking's; ``previous``: the previous pose, a whole frame's motion away), and the registered pose's
error against the ground truth is recorded. No map, no tracking: what the ICP alone gives tracking as its start.
Run:
``OMP_NUM_THREADS=1 python benchmarks/odometry_error.py --noise on --colour 0 0.032``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.data import SyntheticDataset
from mute_slam.geometry import pose_gap
from mute_slam.loops.odometry import DepthOdometry
from mute_slam.trajectory import Trajectory


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--noise", choices=("on", "off"), default="on")
    parser.add_argument("--keyframe-every", type=int, default=5)
    parser.add_argument("--colour", type=float, nargs="+", default=[0.0, 0.032])
    parser.add_argument("--guess", choices=("velocity", "previous"), default="velocity")
    args = parser.parse_args()
    data = SyntheticDataset("room", 200, 320, 240, seed=0, noise=args.noise == "on", max_frames=args.frames)
    frames = [data[i] for i in range(len(data))]
    print(f"synthetic room, {len(frames)} frames, noise {args.noise}, keyframe every {args.keyframe_every}, "
          f"guess {args.guess}, {torch.get_num_threads()} threads")
    print(f"{'colour':>8} {'mean mm':>8} {'median mm':>10} {'p90 mm':>7} {'mean deg':>9} {'refused':>8} {'ms/frame':>9}")
    for colour in args.colour:
        odometry, trajectory = DepthOdometry(colour), Trajectory()
        metres, degrees, refused, seconds = [], [], 0, 0.0
        for frame in frames:
            trajectory.record(frame, frame.pose)
            if frame.index % args.keyframe_every == 0:
                odometry.remember(frame)
                continue
            start = time.perf_counter()
            before = frames[frame.index - 1].pose
            guess = before
            if args.guess == "velocity" and frame.index >= 2:
                guess = before @ torch.linalg.inv(frames[frame.index - 2].pose) @ before
            pose = odometry.pose(frame, guess, trajectory)
            seconds += time.perf_counter() - start
            if pose is None:
                refused += 1
                continue
            m, d = pose_gap(frame.pose, pose)
            metres.append(m * 1000)
            degrees.append(d)
        count = len(metres) + refused
        print(f"{colour:8.3f} {statistics.fmean(metres):8.2f} {statistics.median(metres):10.2f} "
              f"{sorted(metres)[int(0.9 * len(metres))]:7.2f} {statistics.fmean(degrees):9.3f} {refused:8d} "
              f"{1000 * seconds / count:9.1f}")


if __name__ == "__main__":
    main()
