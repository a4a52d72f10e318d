"""Evaluate a finished run folder: ATE from its TUM files and, with a ground-truth mesh, the 3-D and 2-D
reconstruction metrics of its final mesh. Every protocol choice is written next to the numbers."""

from __future__ import annotations

import json
from pathlib import Path

import trimesh

from mute_slam.atomic import atomic_write_json
from mute_slam.errors import DataError
from mute_slam.metrics import mesh_alignment
from mute_slam.metrics.culling import View, cull_mesh
from mute_slam.metrics.depth_l1 import VIEW_CAMERA, depth_l1_split
from mute_slam.metrics.reconstruction import reconstruction_metrics
from mute_slam.metrics.trajectory_report import trajectory_report
from mute_slam.trajectory_io import read_tum


def evaluate_trajectory(run_dir: str | Path, max_difference: float = 0.02, plot: bool = True) -> dict:
    """ATE of ``trajectory/estimated.tum`` against ``trajectory/groundtruth.tum`` (empty without ground truth);
    writes ``trajectory/trajectory.png``."""
    folder = Path(run_dir) / "trajectory"
    gt_path = folder / "groundtruth.tum"
    if not gt_path.is_file():
        return {}
    est_t, est = read_tum(folder / "estimated.tum")
    gt_t, gt = read_tum(gt_path)
    try:
        return trajectory_report(est_t, est, gt_t, gt, folder / "trajectory.png" if plot else None, max_difference)
    except DataError as error:
        raise DataError(f"{gt_path}: {error}") from None


def run_dataset(run_dir: Path):
    """The data set a run used, rebuilt from its saved ``config.yaml``."""
    from mute_slam.run_config import instantiate_data, read_run_config

    return instantiate_data(read_run_config(run_dir / "config.yaml")).dataset


def observing_views(dataset, every: int) -> list[View]:
    """Every ``every``-th frame with a ground-truth pose, as a culling view (its recorded depth)."""
    views = []
    for index in range(0, len(dataset), every):
        frame = dataset[index]
        if frame.pose is not None:
            views.append(View(frame.camera, frame.pose.double().numpy(), frame.depth.numpy()))
    return views


def load_mesh(path: Path, what: str) -> trimesh.Trimesh:
    if not Path(path).is_file():
        raise DataError(f"{what} not found: {path}")
    mesh = trimesh.load(path, process=False, force="mesh")
    if len(mesh.faces) == 0:
        raise DataError(f"{what} {path} has no faces")
    return mesh


ALIGNMENTS = ("none", "icp")


def evaluate_reconstruction(mesh_path: Path, gt_mesh_path: Path, views: list[View] | None, samples: int = 200_000,
                            seed: int = 0, depth_views: int = 100, cull_tolerance: float = 0.06,
                            align: str = "none") -> dict:
    """Accuracy, completion, completion ratios and Depth L1 of a mesh against the ground-truth mesh; both are
    first culled to what ``views`` saw (skipped when ``views`` is None), and with ``align="icp"`` the mesh is
    then moved onto the ground truth (:func:`~mute_slam.metrics.mesh_alignment.align_mesh`, the peers' step)."""
    if align not in ALIGNMENTS:
        raise DataError(f"--align must be one of {', '.join(ALIGNMENTS)}, got {align!r}")
    predicted, ground_truth = load_mesh(mesh_path, "mesh"), load_mesh(gt_mesh_path, "ground-truth mesh")
    if views:
        predicted, ground_truth = cull_mesh(predicted, views, cull_tolerance), cull_mesh(ground_truth, views,
                                                                                         cull_tolerance)
    alignment = None
    if align == "icp":
        try:
            predicted, alignment = mesh_alignment.align_mesh(predicted, ground_truth, seed=seed)
        except ValueError as error:
            raise DataError(f"{mesh_path}: {error}") from None
    results = reconstruction_metrics(predicted, ground_truth, samples, seed).as_dict()
    # Over observed ground truth: the same views' pixels on surface a camera saw (the peers' unseen-point rule's aim).
    results["depth_l1_m"], observed = depth_l1_split(predicted, ground_truth, depth_views, seed, observed_by=views,
                                                     tolerance=cull_tolerance)
    if views:
        results["depth_l1_observed_m"] = observed
    c = VIEW_CAMERA
    results["reconstruction_protocol"] = {
        "mesh": str(mesh_path), "gt_mesh": str(gt_mesh_path),
        "culling": (f"faces (split to edges <= 5 cm) with a vertex in some frustum and at most {cull_tolerance} m "
                    f"behind the recorded depth, {len(views)} ground-truth views, both meshes") if views else "none",
        "samples_per_mesh": samples, "seed": seed,
        "alignment": ("rigid point-to-point ICP of the culled mesh onto the culled ground truth (pairs within "
                      f"{mesh_alignment.MAX_DISTANCE} m, identity start, {mesh_alignment.SAMPLES} surface samples "
                      "each), before every metric" if alignment else "none"),
        "completion_ratio_thresholds_m": [0.05, 0.01],
        "depth_l1": (f"{depth_views} random views inside the ground-truth box (60 %), {c.width}x{c.height} f={c.fx}, "
                     "pixels with ground-truth depth in (0, 19) m, missing predicted depth counts as 0"
                     + ("; depth_l1_observed_m: the same views' pixels whose ground-truth surface point a culling "
                        "view saw (the culling's rule)" if views else "")),
    }
    if alignment:
        results["mesh_alignment"] = alignment.as_dict()
    return results


def evaluate_run(run_dir: str | Path, gt_mesh: str | Path | None = None, mesh: str | Path | None = None,
                 samples: int = 200_000, seed: int = 0, depth_views: int = 100, cull_every: int = 10,
                 cull: bool = True, max_difference: float = 0.02, align: str = "none") -> dict:
    """Everything :func:`evaluate_trajectory` and (with a ground-truth mesh) :func:`evaluate_reconstruction`
    give, written to ``eval.json``. The ground-truth mesh defaults to the one the data set has."""
    run_dir = Path(run_dir)
    if not (run_dir / "trajectory" / "estimated.tum").is_file():
        raise DataError(f"not a finished run folder (no trajectory/estimated.tum): {run_dir}")
    results = evaluate_trajectory(run_dir, max_difference)
    metrics_path = run_dir / "metrics.json"
    recorded = json.loads(metrics_path.read_text()) if metrics_path.is_file() else {}
    gt_mesh = gt_mesh or recorded.get("gt_mesh")
    if gt_mesh:
        views = observing_views(run_dataset(run_dir), cull_every) if cull else None
        results.update(evaluate_reconstruction(Path(mesh or run_dir / "mesh" / "final.ply"), Path(gt_mesh), views,
                                               samples, seed, depth_views, align=align))
    atomic_write_json(run_dir / "eval.json", results)
    return results


def summary(results: dict) -> str:
    """A one-screen text summary of :func:`evaluate_run`'s results."""
    lines = []
    if "ate_rmse_m" in results:
        lines.append(f"ATE RMSE        {results['ate_rmse_m'] * 100:8.2f} cm  ({results['ate_pairs']} poses, "
                     f"mean {results['ate_mean_m'] * 100:.2f}, max {results['ate_max_m'] * 100:.2f} cm)")
    if "mesh_alignment" in results:
        moved = results["mesh_alignment"]["transform"]
        shift = sum(row[3] ** 2 for row in moved[:3]) ** 0.5
        lines.append(f"mesh moved onto the ground truth by ICP first (shift {shift * 100:.2f} cm; "
                     f"{results['mesh_alignment']['inlier_fraction'] * 100:.1f} % of it within 10 cm):")
    if "accuracy_m" in results:
        lines += [f"Accuracy        {results['accuracy_m'] * 100:8.2f} cm",
                  f"Completion      {results['completion_m'] * 100:8.2f} cm",
                  f"Comp. ratio 5cm {results['completion_ratio_5cm'] * 100:8.2f} %",
                  f"Comp. ratio 1cm {results['completion_ratio_1cm'] * 100:8.2f} %",
                  f"Depth L1        {results['depth_l1_m'] * 100:8.2f} cm"]
        if "depth_l1_observed_m" in results:
            lines.append(f"  observed only {results['depth_l1_observed_m'] * 100:8.2f} cm  (pixels on ground truth a "
                         "camera saw)")
    return "\n".join(lines or ["no ground truth: nothing to evaluate"])
