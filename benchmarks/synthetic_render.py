"""Synthetic RGB-D rendering speed at 320x240: compiled vs pure-PyTorch ray casting, both scenes.

Run: ``python benchmarks/synthetic_render.py``. Prints frames per second (median over frames spread
along each scene's trajectory, sensor model on).
"""

from __future__ import annotations

import statistics
import time

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.synthetic.render import DEFAULT_CAMERA, render_frame
from mute_slam.synthetic.scene import build_scene
from mute_slam.synthetic.sensor import SensorModel
from mute_slam.synthetic.texture import shade
from mute_slam.synthetic.trajectory import camera_path


def main() -> None:
    camera = DEFAULT_CAMERA.scaled(320, 240)
    print(f"threads {torch.get_num_threads()}, {camera.width}x{camera.height}")
    print(f"{'scene':<10} {'ray casting':<12} {'ms/frame':>9} {'frames/s':>9} {'cast ms':>8} {'shade ms':>9}")
    for name in ("room", "apartment"):
        scene = build_scene(name)
        poses = torch.tensor(camera_path(scene, 600), dtype=torch.float32)[::40]
        for backend in ("cpp", "torch"):
            scene.cast_camera(poses[0], camera, backend)  # warm-up (and first build of the kernel)
            frame_ms, cast_ms, shade_ms = [], [], []
            for pose in poses:
                start = time.perf_counter()
                hits, directions = scene.cast_camera(pose, camera, backend)
                cast = time.perf_counter()
                points = pose[:3, 3] + torch.nan_to_num(hits.t, posinf=0.0)[:, None] * directions
                shade(points, hits.normal, scene.material_table, hits.index)
                cast_ms.append((cast - start) * 1e3)
                shade_ms.append((time.perf_counter() - cast) * 1e3)
                start = time.perf_counter()
                render_frame(scene, pose, camera, SensorModel(), torch.Generator().manual_seed(0), backend)
                frame_ms.append((time.perf_counter() - start) * 1e3)
            ms = statistics.median(frame_ms)
            print(f"{name:<10} {backend:<12} {ms:>9.1f} {1e3 / ms:>9.1f} {statistics.median(cast_ms):>8.1f} "
                  f"{statistics.median(shade_ms):>9.1f}")


if __name__ == "__main__":
    main()
