"""Where a run's mesh error comes from: distances between the culled meshes, split into the surface band and
what lies far from any true surface (floaters, surfaces guessed in unobserved space), and into holes.

    python benchmarks/mesh_errors.py RUN_FOLDER [--samples 200000] [--far 0.05]

Culls both meshes as ``mute-slam eval`` does (every 10th ground-truth view), samples them, and prints
accuracy (prediction -> truth) and completion (truth -> prediction) as mean, quantiles and the share beyond
``--far``, with the means recomputed without that share: if accuracy falls to the band's value without the
far share, the error is floaters, not surface placement. The first line is the metrics' floor at this sample
count: the ground truth against a second sample of itself (a perfect mesh scores that, not 0: the mean
distance to the nearest of N random surface points is about 1 / (2 sqrt(N / area))).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from mute_slam.evaluation import load_mesh, observing_views, run_dataset
from mute_slam.metrics.culling import cull_mesh
from mute_slam.metrics.reconstruction import sample_surface
from mute_slam.runtime import ieee_denormals


def describe(name: str, distances: np.ndarray, far: float) -> None:
    q = np.quantile(distances, [0.5, 0.9, 0.99])
    near = distances[distances < far]
    print(f"{name:<28} mean {100 * distances.mean():6.2f} cm | median {100 * q[0]:5.2f}  90 % {100 * q[1]:5.2f}  "
          f"99 % {100 * q[2]:6.2f} cm | beyond {100 * far:.0f} cm: {100 * (distances >= far).mean():5.2f} % | "
          f"mean of the rest {100 * near.mean():5.2f} cm")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--mesh", type=Path, help="default: RUN/mesh/final.ply")
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--far", type=float, default=0.05, help="metres: beyond this a point counts as far")
    parser.add_argument("--cull-every", type=int, default=10)
    args = parser.parse_args()
    metrics = json.loads((args.run / "metrics.json").read_text())
    views = observing_views(run_dataset(args.run), args.cull_every)
    predicted = cull_mesh(load_mesh(args.mesh or args.run / "mesh" / "final.ply", "mesh"), views)
    truth = cull_mesh(load_mesh(Path(metrics["gt_mesh"]), "ground-truth mesh"), views)
    pred, gt = sample_surface(predicted, args.samples, 0), sample_surface(truth, args.samples, 1)
    again = sample_surface(truth, args.samples, 2)
    with ieee_denormals():  # cKDTree crashes under mute-slam's flush-to-zero
        tree = cKDTree(gt)
        to_gt, to_pred, floor = tree.query(pred, workers=-1)[0], cKDTree(pred).query(gt, workers=-1)[0], \
            tree.query(again, workers=-1)[0]
    print(f"{args.run}: {len(predicted.faces)} predicted faces after culling, {len(views)} culling views, "
          f"{args.samples} samples per mesh, culled ground truth {truth.area:.1f} m2")
    describe("floor (truth -> truth again)", floor, args.far)
    describe("accuracy (pred -> truth)", to_gt, args.far)
    describe("completion (truth -> pred)", to_pred, args.far)
    print(f"completion ratio < 1 cm {100 * (to_pred < 0.01).mean():.1f} %, < 5 cm {100 * (to_pred < 0.05).mean():.1f} %")


if __name__ == "__main__":
    main()
