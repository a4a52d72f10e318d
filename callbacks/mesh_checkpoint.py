"""Meshes of the map as it grows: ``mesh/frame_%05d.ply`` every N frames and ``mesh/final.ply`` at the end."""

from __future__ import annotations

from pathlib import Path

from typing_extensions import override

from mute_slam.atomic import remove_stale_temporaries
from mute_slam.callbacks.slam_callback import CallbackHooks, SLAMCallback
from mute_slam.errors import DataError
from mute_slam.mesh import extract_mesh, write_mesh
from mute_slam.run_outputs import run_folder


class MeshCheckpoint(SLAMCallback):
    """Extract and write the merged mesh (and, with ``per_submap``, one mesh per sub-map); every mesh it
    extracts goes to the other callbacks' ``on_mesh_extracted`` (TensorBoard shows the final one).

    Args:
        every: frames between meshes; 0 = only the final one.
        voxel: marching-cubes grid spacing in metres.
        per_submap: also write ``mesh/final_submap_K.ply`` for every sub-map at the end.
        ghosts: ``keep`` or ``drop`` the faces behind observed surfaces (see :func:`mute_slam.mesh.extract_mesh`).
    """

    def __init__(self, every: int = 0, voxel: float = 0.04, per_submap: bool = True, ghosts: str = "keep") -> None:
        if every < 0 or voxel <= 0:
            raise DataError(f"MeshCheckpoint needs every >= 0 and voxel > 0, got {every}, {voxel}")
        if ghosts not in ("keep", "drop"):
            raise DataError(f"MeshCheckpoint ghosts must be 'keep' or 'drop', got {ghosts!r}")
        self.every, self.voxel, self.per_submap, self.ghosts = every, voxel, per_submap, ghosts

    @staticmethod
    def folder(trainer) -> Path | None:
        run = run_folder(trainer)
        return None if run is None else run / "mesh"

    def extract(self, trainer, pl_module, frame_index: int, final: bool):
        pl_module.slam_loop.synchronise()  # a mapping worker, if any, finishes first
        mesh = extract_mesh(pl_module.state, self.voxel, ghosts=self.ghosts)
        CallbackHooks(trainer, pl_module).on_mesh_extracted(mesh, frame_index, final)
        return mesh

    @override
    def on_fit_start(self, trainer, pl_module) -> None:
        folder = self.folder(trainer)
        if folder is not None:
            remove_stale_temporaries(folder, ".ply")

    @override
    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        folder = self.folder(trainer)
        if folder is None or not self.every or (batch.index + 1) % self.every:
            return
        write_mesh(self.extract(trainer, pl_module, batch.index, final=False).merged,
                   folder / f"frame_{batch.index:05d}.ply")

    @override
    def on_train_end(self, trainer, pl_module) -> None:
        folder = self.folder(trainer)
        if folder is None or not len(pl_module.scene.multimap):
            return
        mesh = self.extract(trainer, pl_module, len(pl_module.state.trajectory) - 1, final=True)
        write_mesh(mesh.merged, folder / "final.ply")
        if self.per_submap:
            for k, part in mesh.submaps.items():
                write_mesh(part, folder / f"final_submap_{k}.ply")
