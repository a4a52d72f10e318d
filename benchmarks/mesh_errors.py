"""Where a run's mesh error comes from: distances between the culled meshes, split into the surface band and
what lies far from any true surface (floaters, surfaces guessed in unobserved space), and into holes.

    python benchmarks/mesh_errors.py RUN_FOLDER [--samples 200000] [--far 0.05]

Culls both meshes as ``mute-slam eval`` does (every 10th ground-truth view), samples them, and prints
accuracy (prediction -> truth) and completion (truth -> prediction) as mean, quantiles and the share beyond
``--far``, with the means recomputed without that share: if accuracy falls to the band's value without the
far share, the error is floaters, not surface placement. The first line is the metrics' floor at this sample
count: the ground truth against a second sample of itself (a perfect mesh scores that, not 0: the mean
distance to the nearest of N random surface points is about 1 / (2 sqrt(N / area))).

Depth L1 is split into the pixels the mesh misses (they count with depth 0, so a hole costs its whole depth)
and those it hits. With the run's checkpoint, the ground-truth points the mesh misses are binned by their
distance to the nearest keyframe depth point: far from every one means no keyframe saw that surface (hidden
surfaces that the culling's 6 cm tolerance keeps in the ground truth), not that meshing lost it; and the
share of them outside every sub-map (seen, but in no sub-map's box: never encoded).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from mute_slam.evaluation import load_mesh, observing_views, run_dataset
from mute_slam.mesh.observed import keyframe_points
from mute_slam.mesh_command import load_system
from mute_slam.metrics.culling import cull_mesh
from mute_slam.metrics.depth_l1 import view_depths
from mute_slam.metrics.reconstruction import sample_surface
from mute_slam.runtime import ieee_denormals


def describe(name: str, distances: np.ndarray, far: float) -> None:
    q = np.quantile(distances, [0.5, 0.9, 0.99])
    near = distances[distances < far]
    print(f"{name:<28} mean {100 * distances.mean():6.2f} cm | median {100 * q[0]:5.2f}  90 % {100 * q[1]:5.2f}  "
          f"99 % {100 * q[2]:6.2f} cm | beyond {100 * far:.0f} cm: {100 * (distances >= far).mean():5.2f} % | "
          f"mean of the rest {100 * near.mean():5.2f} cm")


def depth_l1_split(predicted, truth, views: int, observed_by) -> None:
    """Depth L1 over the views ``mute-slam eval`` uses (seed 0, the first ``views``), missed and hit pixels apart,
    over all pixels and over those whose surface a culling view saw."""
    errors, depths, seen = [], [], []
    for depth, gt, observed in view_depths(predicted, truth, views, observed_by=observed_by):
        errors.append(np.abs(depth - gt))
        depths.append(depth)
        seen.append(observed)
    errors, depths, seen = np.concatenate(errors), np.concatenate(depths), np.concatenate(seen)
    for name, keep in [("all pixels", np.ones_like(seen)), ("observed pixels", seen)]:
        error, hit = errors[keep], depths[keep] > 0
        print(f"Depth L1 ({views} views, {name}, {100 * keep.mean():.0f} %) {100 * error.mean():.2f} cm: missed "
              f"{100 * (~hit).mean():.2f} % of the pixels ({100 * error[~hit].sum() / error.sum():.0f} % of it) | "
              f"hit pixels mean {100 * error[hit].mean():.2f} cm, median {100 * np.median(error[hit]):.2f} cm, "
              f"beyond 5 cm {100 * (error[hit] >= 0.05).mean():.2f} %")


def holes_by_observation(run: Path, gt: np.ndarray, to_pred: np.ndarray, far: float) -> None:
    """The ground-truth points farther than ``far`` from the mesh, by distance to the nearest keyframe depth point."""
    state = load_system(run / "checkpoints" / "last.ckpt").state
    with ieee_denormals():
        to_seen = cKDTree(keyframe_points(state.keyframes, state.trajectory).numpy()).query(gt, workers=-1)[0]
    holes = to_pred >= far
    print(f"ground truth farther than {100 * far:.0f} cm from the mesh: {100 * holes.mean():.2f} %; by distance to "
          f"the nearest of {len(state.keyframes)} keyframes' depth points:")
    for low, high in [(0, 0.03), (0.03, 0.06), (0.06, 0.1), (0.1, np.inf)]:
        band = (to_seen >= low) & (to_seen < high)
        print(f"  {100 * low:3.0f}-{100 * high:<4.0f}cm: {100 * band.mean():5.2f} % of the ground truth, "
              f"{100 * holes[band].mean() if band.any() else 0:5.1f} % of it missed, "
              f"{100 * (holes & band).sum() / max(holes.sum(), 1):3.0f} % of the misses")
    # A point no sub-map contains is never encoded: rays ending there are dropped, so it cannot be meshed.
    outside = (state.scene.multimap.route(torch.from_numpy(gt).float()) < 0).numpy()
    print(f"  outside every sub-map: {100 * outside.mean():5.2f} % of the ground truth, "
          f"{100 * (holes & outside).sum() / max(holes.sum(), 1):3.0f} % of the misses "
          f"({len(state.scene.multimap)} sub-maps)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--mesh", type=Path, help="default: RUN/mesh/final.ply")
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--far", type=float, default=0.05, help="metres: beyond this a point counts as far")
    parser.add_argument("--cull-every", type=int, default=10)
    parser.add_argument("--depth-views", type=int, default=20, help="views for the Depth L1 split (0: skip)")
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
    if args.depth_views:
        depth_l1_split(predicted, truth, args.depth_views, views)
    if (args.run / "checkpoints" / "last.ckpt").is_file():
        holes_by_observation(args.run, gt, to_pred, args.far)


if __name__ == "__main__":
    main()
