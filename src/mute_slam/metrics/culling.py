"""Cull a mesh to what the cameras saw: in some frustum and not behind the recorded depth (ESLAM's rule)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from mute_slam.structures import Camera


@dataclass
class View:
    """A camera that observed the scene: intrinsics, camera-to-world pose (OpenCV axes), depth (H, W) in m."""

    camera: Camera
    pose: np.ndarray
    depth: np.ndarray


def seen_vertices(vertices: np.ndarray, views: list[View], tolerance: float = 0.06) -> np.ndarray:
    """(N,) bool: the vertex projects inside some view with a valid depth d and lies at most ``tolerance``
    behind it (z <= d + tolerance); occluded or out-of-frustum everywhere means unseen."""
    vertices = np.asarray(vertices, dtype=np.float64)
    seen = np.zeros(len(vertices), dtype=bool)
    for view in views:
        c = view.camera
        world_to_camera = np.linalg.inv(view.pose)
        p = vertices @ world_to_camera[:3, :3].T + world_to_camera[:3, 3]
        z = p[:, 2]
        front = z > 1e-6
        u = np.full(len(z), -1, dtype=np.int64)
        v = np.full(len(z), -1, dtype=np.int64)
        u[front] = np.round(p[front, 0] / z[front] * c.fx + c.cx).astype(np.int64)
        v[front] = np.round(p[front, 1] / z[front] * c.fy + c.cy).astype(np.int64)
        inside = front & (u >= 0) & (u < c.width) & (v >= 0) & (v < c.height)
        measured = np.zeros(len(z))
        measured[inside] = view.depth[v[inside], u[inside]]
        seen |= inside & (measured > 0) & (z <= measured + tolerance)
    return seen


def cull_mesh(mesh: trimesh.Trimesh, views: list[View], tolerance: float = 0.06,
              max_edge: float | None = 0.05) -> trimesh.Trimesh:
    """The faces of ``mesh`` with at least one seen vertex (a face goes only when all three are unseen).

    The vertex rule needs small faces: a ground-truth wall made of two triangles has its vertices in the room's
    corners, unseen, so faces are first split until no edge exceeds ``max_edge`` metres (None: as they are).
    """
    if max_edge is not None and len(mesh.edges) and mesh.edges_unique_length.max() > max_edge:
        vertices, faces = trimesh.remesh.subdivide_to_size(mesh.vertices, mesh.faces, max_edge)
        mesh = trimesh.Trimesh(vertices, faces, process=False)
    seen = seen_vertices(mesh.vertices, views, tolerance)
    keep = seen[mesh.faces].any(axis=1)
    culled = mesh.copy()
    culled.update_faces(keep)
    culled.remove_unreferenced_vertices()
    return culled
