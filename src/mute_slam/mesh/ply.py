"""Writing meshes: PLY with vertex colours, atomically (a kill leaves the previous file intact)."""

from __future__ import annotations

from pathlib import Path

import trimesh

from mute_slam.atomic import atomic_write


def write_mesh(mesh: trimesh.Trimesh, path: Path) -> None:
    atomic_write(path, lambda tmp: mesh.export(tmp, file_type="ply"))
