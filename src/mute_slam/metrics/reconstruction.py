"""3-D reconstruction metrics: accuracy, completion and completion ratios on seeded surface samples."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import trimesh

from mute_slam.runtime import ieee_denormals


@dataclass
class ReconstructionMetrics:
    """Distances in metres between surface samples of the prediction and the ground truth."""

    accuracy_m: float  # mean distance prediction -> ground truth
    completion_m: float  # mean distance ground truth -> prediction
    completion_ratio_5cm: float  # fraction of ground-truth samples within 5 cm of the prediction
    completion_ratio_1cm: float  # ... within 1 cm

    def as_dict(self) -> dict:
        return asdict(self)


def sample_surface(mesh: trimesh.Trimesh, count: int, seed: int) -> np.ndarray:
    """(count, 3) area-weighted random points on ``mesh``, reproducible for a seed."""
    if len(mesh.faces) == 0:
        raise ValueError("cannot sample an empty mesh")
    points, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
    return np.asarray(points)


def reconstruction_metrics(predicted: trimesh.Trimesh, ground_truth: trimesh.Trimesh, samples: int = 200_000,
                           seed: int = 0) -> ReconstructionMetrics:
    """The peers' 3-D metrics (NICE-SLAM/ESLAM/Co-SLAM eval_recon) on ``samples`` points per mesh, plus the
    1 cm completion ratio MUTE-SLAM reports."""
    from scipy.spatial import cKDTree

    pred = sample_surface(predicted, samples, seed)
    gt = sample_surface(ground_truth, samples, seed + 1)
    with ieee_denormals():
        to_gt = cKDTree(gt).query(pred, workers=-1)[0]
        to_pred = cKDTree(pred).query(gt, workers=-1)[0]
    return ReconstructionMetrics(float(to_gt.mean()), float(to_pred.mean()), float((to_pred < 0.05).mean()),
                                 float((to_pred < 0.01).mean()))
