"""Meshes of the map as it grows: ``mesh/frame_%05d.ply`` every N frames and ``mesh/final.ply`` at the end."""

from __future__ import annotations

from pathlib import Path

import lightning as L

from mute_slam.atomic import atomic_write, remove_stale_temporaries
from mute_slam.mesh import extract_mesh
from mute_slam.run_outputs import run_folder


def write_mesh(mesh, path: Path) -> None:
    """PLY with vertex colours, written atomically (a kill leaves the previous file intact)."""
    atomic_write(path, lambda tmp: mesh.export(tmp, file_type="ply"))


class MeshCheckpoint(L.Callback):
    """Extract and write the merged mesh (and, with ``per_submap``, one mesh per sub-map).

    Args:
        every: frames between meshes; 0 = only the final one.
        voxel: marching-cubes grid spacing in metres.
        per_submap: also write ``mesh/final_submap_K.ply`` for every sub-map at the end.
    """

    def __init__(self, every: int = 0, voxel: float = 0.04, per_submap: bool = True) -> None:
        if every < 0 or voxel <= 0:
            raise ValueError(f"MeshCheckpoint needs every >= 0 and voxel > 0, got {every}, {voxel}")
        self.every, self.voxel, self.per_submap = every, voxel, per_submap

    @staticmethod
    def folder(trainer) -> Path | None:
        run = run_folder(trainer)
        return None if run is None else run / "mesh"

    def on_fit_start(self, trainer, pl_module) -> None:
        folder = self.folder(trainer)
        if folder is not None:
            remove_stale_temporaries(folder, ".ply")

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        folder = self.folder(trainer)
        if folder is None or not self.every or (batch.index + 1) % self.every:
            return
        write_mesh(extract_mesh(pl_module, self.voxel).merged, folder / f"frame_{batch.index:05d}.ply")

    def on_train_end(self, trainer, pl_module) -> None:
        folder = self.folder(trainer)
        if folder is None or not len(pl_module.multimap):
            return
        mesh = extract_mesh(pl_module, self.voxel)
        write_mesh(mesh.merged, folder / "final.ply")
        if self.per_submap:
            for k, part in mesh.submaps.items():
                write_mesh(part, folder / f"final_submap_{k}.ply")
