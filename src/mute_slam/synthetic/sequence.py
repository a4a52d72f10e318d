"""Writing a synthetic sequence to disk in the Replica (NICE-SLAM) layout, atomically."""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from mute_slam.atomic import atomic_write, atomic_write_text, temporary_folder
from mute_slam.structures import Camera
from mute_slam.synthetic.render import DEFAULT_CAMERA, render_frame
from mute_slam.synthetic.scene import build_scene
from mute_slam.synthetic.sensor import SensorModel
from mute_slam.synthetic.trajectory import camera_path

DEPTH_SCALE = 6553.5  # Replica's: uint16 / 6553.5 = metres, so at most 10 m
JPEG_QUALITY = 95


@dataclass(frozen=True)
class SequenceSpec:
    """Everything that determines a synthetic sequence (same spec, same bytes).

    Args:
        scene: ``room`` or ``apartment``.
        frames: number of frames.
        width, height: image size; intrinsics are the 640x480 default scaled to it.
        seed: scene layout, trajectory wobble and sensor noise.
        noise: apply the sensor model (depth noise and holes, colour noise).
        path: the scene's ``default`` camera path or its ``loop`` tour (see :func:`camera_path`).
    """

    scene: str = "room"
    frames: int = 300
    width: int = 640
    height: int = 480
    seed: int = 0
    noise: bool = True
    path: str = "default"

    @property
    def camera(self) -> Camera:
        return DEFAULT_CAMERA.scaled(self.width, self.height)

    def key(self) -> str:
        path = "" if self.path == "default" else f"-{self.path}"
        return (f"{self.scene}{path}-f{self.frames}-{self.width}x{self.height}-s{self.seed}-"
                f"{'noisy' if self.noise else 'exact'}")


def render_sequence(spec: SequenceSpec):
    """Yield (index, rgb (H, W, 3), depth (H, W), pose (4, 4)) of every frame; also returns nothing else."""
    scene = build_scene(spec.scene, spec.seed)
    poses = camera_path(scene, spec.frames, spec.seed, spec.path)
    sensor = SensorModel() if spec.noise else None
    for i, pose in enumerate(poses):
        generator = torch.Generator().manual_seed(spec.seed * 1_000_003 + i)
        rgb, depth = render_frame(scene, torch.from_numpy(pose), spec.camera, sensor, generator)
        yield i, rgb, depth, pose


# 2: the surface of the union of the solids, without the faces hidden inside them (2026-12-24).
MESH_VERSION = 2


def _description(spec: SequenceSpec) -> str:
    """``sequence.json``'s text: the spec and the ground-truth mesh's version."""
    return json.dumps({**spec.__dict__, "mesh_version": MESH_VERSION}, indent=2) + "\n"


def mesh_is_current(folder: Path) -> bool:
    """Whether ``folder``'s ``mesh.ply`` was written by this version's :meth:`Scene.mesh`."""
    return json.loads((Path(folder) / "sequence.json").read_text()).get("mesh_version") == MESH_VERSION


def write_ground_truth_mesh(spec: SequenceSpec, folder: Path) -> None:
    """(Re)write ``folder/mesh.ply`` and the mesh version in ``sequence.json``, each atomically: a sequence
    cached by an older version gets the current ground truth without rendering its frames again."""
    mesh = build_scene(spec.scene, spec.seed).mesh()
    atomic_write(Path(folder) / "mesh.ply", lambda tmp: mesh.export(tmp))  # the temporary name ends in .ply
    if (Path(folder) / "sequence.json").is_file():
        atomic_write_text(Path(folder) / "sequence.json", _description(spec))


def write_sequence(spec: SequenceSpec, out: str | Path, overwrite: bool = False) -> Path:
    """Write ``spec`` to ``out`` in the Replica layout and return ``out``.

    Layout: ``results/frame%06d.jpg``, ``results/depth%06d.png`` (uint16, scale 6553.5), ``traj.txt`` (one
    row-major 4x4 camera-to-world per line), ``mesh.ply`` (ground truth), ``cam_params.json`` and
    ``sequence.json`` (the spec). Everything goes to a temporary sibling folder first and is renamed into
    place, so an interrupted run leaves nothing half-written under ``out``.
    """
    import cv2

    out = Path(out)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise FileExistsError(f"{out} exists and is not empty (pass --overwrite to replace it)")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_folder(out)
    try:
        results = tmp / "results"
        results.mkdir()
        rows = []
        for i, rgb, depth, pose in render_sequence(spec):
            bgr = (rgb.numpy()[..., ::-1] * 255 + 0.5).astype(np.uint8)
            cv2.imwrite(str(results / f"frame{i:06d}.jpg"), bgr, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
            raw = np.round(depth.numpy().astype(np.float64) * DEPTH_SCALE)
            raw[(raw > 65535) | (raw < 0)] = 0  # beyond 10 m the format cannot store it: invalid
            cv2.imwrite(str(results / f"depth{i:06d}.png"), raw.astype(np.uint16))
            rows.append(" ".join(f"{v:.10e}" for v in pose.reshape(-1)))
        (tmp / "traj.txt").write_text("\n".join(rows) + "\n")
        write_ground_truth_mesh(spec, tmp)
        cam = spec.camera
        params = {"camera": {"w": cam.width, "h": cam.height, "fx": cam.fx, "fy": cam.fy, "cx": cam.cx,
                             "cy": cam.cy, "scale": DEPTH_SCALE}}
        (tmp / "cam_params.json").write_text(json.dumps(params, indent=2) + "\n")
        (tmp / "sequence.json").write_text(_description(spec))
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
