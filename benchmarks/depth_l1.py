"""Depth L1 ray casting: trimesh's Embree intersector (embreex, a dependency) against its pure-NumPy one.

    python benchmarks/depth_l1.py [--views 3] [--size 100]

Renders the synthetic room's ground-truth mesh from the same seeded virtual views with both intersectors,
checks they agree, and prints rays per second of each and the speed-up (last line).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh
from trimesh.ray.ray_triangle import RayMeshIntersector as NumpyIntersector

from mute_slam.metrics.depth_l1 import render_depth, virtual_views
from mute_slam.structures import Camera
from mute_slam.synthetic.scene import build_room


def timed(mesh: trimesh.Trimesh, poses, camera: Camera) -> tuple[float, list[np.ndarray]]:
    start = time.perf_counter()
    depths = [render_depth(mesh, pose, camera) for pose in poses]
    return time.perf_counter() - start, depths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=3)
    parser.add_argument("--size", type=int, default=100, help="image width = height in pixels")
    args = parser.parse_args()
    camera = Camera(args.size, args.size, 0.6 * args.size, 0.6 * args.size, (args.size - 1) / 2, (args.size - 1) / 2)
    room = build_room(0).mesh()
    poses = virtual_views(room, args.views, seed=0)
    rays = args.views * args.size**2
    fast = room.copy()
    print(f"mesh: {len(room.faces)} faces; {args.views} views of {args.size}x{args.size} = {rays} rays")
    print(f"intersector in use by default: {type(fast.ray).__module__}")
    fast_s, fast_depth = timed(fast, poses, camera)
    slow = room.copy()
    slow.ray = NumpyIntersector(slow)
    slow_s, slow_depth = timed(slow, poses, camera)
    agree = max(float(np.abs(a - b).max()) for a, b in zip(fast_depth, slow_depth))
    print(f"{'embree (embreex)':<22}{rays / fast_s:>12.0f} rays/s")
    print(f"{'pure NumPy':<22}{rays / slow_s:>12.0f} rays/s")
    print(f"max depth difference: {agree * 1000:.3f} mm")
    print(f"speedup embree vs numpy: {slow_s / fast_s:.1f}x")


if __name__ == "__main__":
    main()
