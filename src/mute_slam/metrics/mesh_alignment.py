"""Rigid ICP of a predicted mesh onto the ground truth, as the peers' eval_recon does before its metrics.

NICE-SLAM and ESLAM (whose evaluation MUTE-SLAM reports) align the reconstruction with Open3D's point-to-point
ICP (correspondences within 0.1 m, identity start) before accuracy, completion and Depth L1; that removes the
rigid part of the trajectory's error from the mesh figures. They run it on mesh vertices; here it runs on
surface samples of both meshes, because a ground-truth mesh of large flat triangles (the synthetic scenes') has
too few vertices to stand for its surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from mute_slam.metrics.ate import align_trajectories
from mute_slam.metrics.reconstruction import sample_surface
from mute_slam.runtime import ieee_denormals

MAX_DISTANCE = 0.1  # metres: the peers' correspondence threshold
SAMPLES = 100_000  # surface points per mesh


@dataclass
class MeshAlignment:
    """The 4x4 transform taking the prediction onto the ground truth, and how well it fits."""

    transform: np.ndarray
    iterations: int
    inlier_fraction: float  # predicted samples within ``max_distance`` of the ground truth after alignment
    inlier_rmse_m: float

    def as_dict(self) -> dict:
        return {"transform": self.transform.round(8).tolist(), "iterations": self.iterations,
                "inlier_fraction": self.inlier_fraction, "inlier_rmse_m": self.inlier_rmse_m}


def icp(source: np.ndarray, target: np.ndarray, max_distance: float = MAX_DISTANCE, iterations: int = 30,
        tolerance: float = 1e-6) -> MeshAlignment:
    """Point-to-point ICP of ``source`` (N, 3) onto ``target`` (M, 3) from the identity: each step pairs every
    source point with its nearest target point, keeps pairs within ``max_distance`` and solves the rigid fit
    (Umeyama); it stops after ``iterations`` or when the inlier RMSE changes by less than ``tolerance``
    (relative), Open3D's criteria."""
    from scipy.spatial import cKDTree

    with ieee_denormals():  # cKDTree crashes under mute-slam's flush-to-zero
        tree = cKDTree(target)

        def pairs(transform: np.ndarray):
            moved = source @ transform[:3, :3].T + transform[:3, 3]
            return moved, *tree.query(moved, distance_upper_bound=max_distance, workers=-1)

        transform, previous, done = np.eye(4), np.inf, 0
        for done in range(1, iterations + 1):
            moved, distance, nearest = pairs(transform)
            inliers = np.isfinite(distance)
            if inliers.sum() < 3:
                raise ValueError(f"ICP: fewer than 3 points of the prediction lie within {max_distance} m of the "
                                 "ground truth; the meshes do not overlap")
            rmse = float(np.sqrt((distance[inliers] ** 2).mean()))
            if abs(previous - rmse) <= tolerance * rmse:
                break  # ``distance`` is already that of the final transform
            previous = rmse
            rotation, translation, _ = align_trajectories(moved[inliers], target[nearest[inliers]])
            step = np.eye(4)
            step[:3, :3], step[:3, 3] = rotation, translation
            transform = step @ transform
        else:
            distance = pairs(transform)[1]
    inliers = np.isfinite(distance)
    return MeshAlignment(transform, done, float(inliers.mean()), float(np.sqrt((distance[inliers] ** 2).mean())))


def align_mesh(predicted: trimesh.Trimesh, ground_truth: trimesh.Trimesh, samples: int = SAMPLES, seed: int = 0,
               max_distance: float = MAX_DISTANCE) -> tuple[trimesh.Trimesh, MeshAlignment]:
    """``predicted`` moved onto ``ground_truth`` by :func:`icp` on ``samples`` surface points of each."""
    alignment = icp(sample_surface(predicted, samples, seed + 10), sample_surface(ground_truth, samples, seed + 11),
                    max_distance)
    moved = predicted.copy()
    moved.apply_transform(alignment.transform)
    return moved, alignment
