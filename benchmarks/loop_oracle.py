"""How much could loop closure gain on a finished run? A pose graph over the run's keyframes with exact loop
edges, as a place recognition that never misses and a registration that is never wrong would give.

Nodes: every ``--every``-th frame of the run's estimated trajectory; odometry edges: their relative poses in that
estimate (what ``LoopCloser.close`` uses). Loop edges, exact (from the ground truth), in two sets:

- ``closed``: the pairs the run closed (``metrics.json``'s ``loop_closures``);
- ``revisits``: every node with an older node (at least ``--min-gap`` frames back) whose true camera centre lies
  within ``--radius`` metres, the nearest one, whatever the heading (ORB matches only similar views).

Printed: the nodes' ATE (rigid alignment, as ``mute-slam eval``) for the estimate and after each graph. When
even ``revisits`` leaves the ATE near the estimate's, the error lies where no revisit brackets it (drift in an
excursion, or a map that bent with the poses and so agrees with them), and no loop closure can halve it. Run::

    python benchmarks/loop_oracle.py runs/synthetic_loop/version_0

The last line is ``revisits ATE: <cm> cm``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from mute_slam import pose_graph
from mute_slam.metrics.ate import absolute_trajectory_error
from mute_slam.trajectory_io import read_tum

# The odometry's standard deviations: 5 mm and 0.14 degrees per 5 frames, the relative error of both tracking and
# keyframe-to-keyframe ICP on the synthetic apartment's loop (2026-12-21); loop edges are exact, so tighter.
ODOMETRY_SIGMA = (0.005, 0.0025)
LOOP_SIGMA = (0.001, 0.001)


def revisits(positions: np.ndarray, frames: np.ndarray, radius: float, min_gap: int) -> list[tuple[int, int]]:
    """(older node, node) pairs: for each node the nearest older node at least ``min_gap`` frames back within
    ``radius`` metres (true positions), if any."""
    pairs = []
    for j in range(len(frames)):
        older = np.flatnonzero(frames <= frames[j] - min_gap)
        if not len(older):
            continue
        distance = np.linalg.norm(positions[older] - positions[j], axis=1)
        if distance.min() <= radius:
            pairs.append((int(older[distance.argmin()]), j))
    return pairs


def corrected(estimated: np.ndarray, truth: np.ndarray, pairs: list[tuple[int, int]]) -> np.ndarray:
    """The estimate's nodes after a pose graph with exact edges at ``pairs``."""
    edges = [pose_graph.Edge(n, n + 1, np.linalg.inv(estimated[n]) @ estimated[n + 1], *ODOMETRY_SIGMA)
             for n in range(len(estimated) - 1)]
    edges += [pose_graph.Edge(i, j, np.linalg.inv(truth[i]) @ truth[j], *LOOP_SIGMA) for i, j in pairs]
    # Exact edges are no outliers: a quadratic loss (a huge Huber corner), and iterations enough to converge.
    return pose_graph.optimise(estimated, edges, fixed=0, robust_scale=1e6, max_iterations=2000)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run folder with trajectory/estimated.tum and groundtruth.tum")
    parser.add_argument("--every", type=int, default=5, help="a node every N frames (default 5, the keyframes)")
    parser.add_argument("--radius", type=float, default=0.3, help="revisit radius in metres (default 0.3)")
    parser.add_argument("--min-gap", type=int, default=100, help="frames between a revisit's nodes (default 100)")
    args = parser.parse_args()
    stamps, estimated = read_tum(args.run / "trajectory" / "estimated.tum")
    truth_stamps, truth = read_tum(args.run / "trajectory" / "groundtruth.tum")
    if len(truth) != len(estimated) or not np.allclose(stamps, truth_stamps):
        raise SystemExit(f"{args.run}: the estimated and ground-truth trajectories do not pair one to one")
    frames = np.arange(0, len(estimated), args.every)
    estimated, truth = estimated[frames], truth[frames]
    node = {int(f): n for n, f in enumerate(frames)}
    metrics = json.loads((args.run / "metrics.json").read_text()) if (args.run / "metrics.json").is_file() else {}
    closed = [(node[c["match"]], node[c["frame"]]) for c in metrics.get("loop_closures", [])
              if c["match"] in node and c["frame"] in node]
    sets = {"closed": closed, "revisits": revisits(truth[:, :3, 3], frames, args.radius, args.min_gap)}

    def ate(poses: np.ndarray) -> float:
        return 100 * absolute_trajectory_error(poses[:, :3, 3], truth[:, :3, 3]).rmse

    print(f"{args.run}: {len(frames)} nodes (every {args.every} frames); estimate ATE {ate(estimated):.2f} cm")
    result = {}
    for name, pairs in sets.items():
        result[name] = ate(corrected(estimated, truth, pairs)) if pairs else ate(estimated)
        at = sorted({int(frames[j]) for _, j in pairs})
        where = f"frames {at[0]}-{at[-1]}" if at else "none"
        print(f"  {name:10s} {len(pairs):4d} exact loop edges ({where}): ATE {result[name]:.2f} cm")
    print(f"revisits ATE: {result['revisits']:.2f} cm")


if __name__ == "__main__":
    main()
