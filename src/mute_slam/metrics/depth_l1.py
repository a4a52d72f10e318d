"""Depth L1 on virtual views: both meshes ray-cast (headless, CPU) from random poses inside the scene."""

from __future__ import annotations

import numpy as np
import trimesh

from mute_slam.metrics.culling import View, seen_vertices
from mute_slam.structures import Camera

# The peers render 1000 views at 500x500 with f = 300; the same field of view at 200x200 by default on a CPU.
VIEW_CAMERA = Camera(200, 200, 120.0, 120.0, 99.5, 99.5)


def look_rotation(forward: np.ndarray) -> np.ndarray:
    """Camera-to-world rotation (OpenCV axes: z forward) looking along ``forward``."""
    z = forward / np.linalg.norm(forward)
    helper = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def render_depth(mesh: trimesh.Trimesh, pose: np.ndarray, camera: Camera) -> np.ndarray:
    """(H, W) z-depth of ``mesh`` seen from ``pose``; 0 where no surface is hit."""
    directions = camera.pixel_directions().reshape(-1, 3).double().numpy()
    world = directions @ pose[:3, :3].T
    origins = np.broadcast_to(pose[:3, 3], world.shape)
    hits, rays, _ = mesh.ray.intersects_location(origins, world / np.linalg.norm(world, axis=1, keepdims=True),
                                                 multiple_hits=False)
    depth = np.zeros(len(directions))
    depth[rays] = (hits - pose[:3, 3]) @ pose[:3, 2]  # distance along the optical axis
    return depth.reshape(camera.height, camera.width)


def virtual_views(ground_truth: trimesh.Trimesh, count: int, seed: int, shrink: float = 0.6) -> list[np.ndarray]:
    """``count`` camera-to-world poses: centres uniform in the ground-truth mesh's box shrunk to ``shrink`` of
    its size about its centre, directions uniform on the sphere (seeded)."""
    rng = np.random.default_rng(seed)
    low, high = ground_truth.bounds
    centre, half = (low + high) / 2, (high - low) / 2 * shrink
    poses = []
    for _ in range(count):
        pose = np.eye(4)
        pose[:3, :3] = look_rotation(rng.normal(size=3))
        pose[:3, 3] = centre + rng.uniform(-1, 1, 3) * half
        poses.append(pose)
    return poses


def view_depths(predicted: trimesh.Trimesh, ground_truth: trimesh.Trimesh, views: int = 100, seed: int = 0,
                camera: Camera = VIEW_CAMERA, shrink: float = 0.6, min_valid: int = 100, max_depth: float = 19.0,
                observed_by: list[View] | None = None, tolerance: float = 0.06):
    """Yield ``(predicted, ground truth, observed)`` depths of each virtual view's pixels with ground-truth depth
    in (0, ``max_depth``) (Co-SLAM's mask; a pixel the prediction misses has depth 0), and which of those pixels'
    ground-truth surface points one of ``observed_by`` saw (:func:`~mute_slam.metrics.culling.seen_vertices`;
    all of them without). Views with at most ``min_valid`` such pixels are replaced by new random ones."""
    rng_seed, used = seed, 0
    directions = camera.pixel_directions().reshape(-1, 3).double().numpy()
    while used < views:
        for pose in virtual_views(ground_truth, views - used, rng_seed, shrink):
            gt = render_depth(ground_truth, pose, camera).reshape(-1)
            valid = (gt > 0) & (gt < max_depth)
            if valid.sum() <= min_valid:
                continue
            observed = np.ones(int(valid.sum()), dtype=bool)
            if observed_by is not None:
                surface = (directions[valid] * gt[valid, None]) @ pose[:3, :3].T + pose[:3, 3]
                observed = seen_vertices(surface, observed_by, tolerance)
            yield render_depth(predicted, pose, camera).reshape(-1)[valid], gt[valid], observed
            used += 1
        rng_seed += 1
        if rng_seed - seed > 100:
            raise ValueError("could not find virtual views that see the ground-truth mesh")


def depth_l1_split(predicted: trimesh.Trimesh, ground_truth: trimesh.Trimesh, views: int = 100, seed: int = 0,
                   camera: Camera = VIEW_CAMERA, shrink: float = 0.6, min_valid: int = 100, max_depth: float = 19.0,
                   observed_by: list[View] | None = None, tolerance: float = 0.06) -> tuple[float, float]:
    """Mean |depth_pred - depth_gt| in metres over the pixels of :func:`view_depths` (a pixel the prediction
    misses counts with depth 0), and over the observed ones among them, from one rendering of the views."""
    errors, observed = [], []
    for depth, gt, seen in view_depths(predicted, ground_truth, views, seed, camera, shrink, min_valid, max_depth,
                                       observed_by, tolerance):
        errors.append(np.abs(depth - gt))
        observed.append(seen)
    errors, observed = np.concatenate(errors), np.concatenate(observed)
    return float(errors.mean()), float(errors[observed].mean()) if observed.any() else float("nan")


def depth_l1(predicted: trimesh.Trimesh, ground_truth: trimesh.Trimesh, views: int = 100, seed: int = 0,
             camera: Camera = VIEW_CAMERA, shrink: float = 0.6, min_valid: int = 100,
             max_depth: float = 19.0, observed_by: list[View] | None = None, tolerance: float = 0.06) -> float:
    """:func:`depth_l1_split` over all pixels, or with ``observed_by`` over the observed ones."""
    split = depth_l1_split(predicted, ground_truth, views, seed, camera, shrink, min_valid, max_depth, observed_by,
                           tolerance)
    return split[0] if observed_by is None else split[1]
