"""Marching cubes (scikit-image) over the union of the sub-maps, one global grid.

One grid for all sub-maps, with each node's TSDF taken from the sub-map that owns it (oldest wins, the
rule used in training), gives one surface without seams or duplicate faces where boxes overlap; the
per-sub-map meshes are that surface split by the owner of each face.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import trimesh

from mute_slam.errors import DataError
from mute_slam.map.scene import Scene
from mute_slam.mesh.observed import in_some_frustum, keyframe_points, observed_nodes, viewers
from mute_slam.state import SLAMState

SLAB = 64  # grid nodes along x per marching-cubes call: memory follows a slab, not the sub-maps' whole box


@dataclass
class MapMesh:
    """The merged mesh, and the same faces split by owning sub-map (index -> mesh)."""

    merged: trimesh.Trimesh
    submaps: dict[int, trimesh.Trimesh]


def _grid(scene: Scene, voxel: float):
    corners = torch.cat([s.corners() for s in scene.multimap.submaps]).cpu()  # boxes a loop closure turned too
    low, high = corners.min(0).values, corners.max(0).values
    shape = tuple(int(n) for n in torch.floor((high - low) / voxel).long() + 1)
    return low, shape


@torch.no_grad()
def _query(scene: Scene, points: torch.Tensor, chunk: int, colour: bool) -> torch.Tensor:
    out = []
    for start in range(0, len(points), chunk):
        tsdf, rgb = scene.field(points[start : start + chunk])
        out.append(rgb if colour else tsdf)
    return torch.cat(out) if out else points.new_zeros((0, 3) if colour else (0,))


def whole_cubes(known: torch.Tensor) -> torch.Tensor:
    """Cubes whose 8 corners are all known, as scikit-image's ``mask`` names them: by their highest corner
    (``mask[i, j, k]`` lets the cube from (i-1, j-1, k-1) to (i, j, k) through). A cube with an unknown corner
    would put a false surface between real TSDF and the filler value."""
    cubes = torch.zeros_like(known)
    inner = known[1:, 1:, 1:].clone()
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                inner &= known[dx : dx + known.shape[0] - 1, dy : dy + known.shape[1] - 1, dz : dz + known.shape[2] - 1]
    cubes[1:, 1:, 1:] = inner
    return cubes


def slab_marching_cubes(linear: torch.Tensor, tsdf: torch.Tensor, shape: tuple[int, int, int],
                        slab: int = SLAB) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (in grid units) and faces of the zero level set through the known nodes (``linear``: sorted
    row-major indices into ``shape``, with their ``tsdf``), one slab of ``slab`` + 1 node planes along x at a
    time. Neighbouring slabs share a plane, on which both compute the same vertices from the same two node
    values; those are merged, so the mesh is the one a single call over the whole grid gives, while the dense
    volume scikit-image needs is a slab's, not the whole box's (at 1 cm a room's box holds 300 M nodes)."""
    from skimage.measure import marching_cubes

    plane = shape[1] * shape[2]
    vertices, faces, count = [], [], 0
    for start in range(0, shape[0] - 1 if min(shape) >= 2 else 0, slab):
        stop = min(start + slab, shape[0] - 1)
        # ``linear`` is sorted: the slab's nodes are one run of it
        first, end = torch.searchsorted(linear, torch.tensor([start * plane, (stop + 1) * plane])).tolist()
        local = linear[first:end] - start * plane
        size = (stop - start + 1, shape[1], shape[2])
        volume, known = torch.ones(size), torch.zeros(size, dtype=torch.bool)
        volume.view(-1)[local], known.view(-1)[local] = tsdf[first:end], True
        mask = whole_cubes(known)
        if not (volume.min() < 0 < volume.max()) or not bool(mask.any()):
            continue
        try:
            verts, tris, _, _ = marching_cubes(volume.numpy(), level=0.0, mask=mask.numpy())
        except RuntimeError as error:  # scikit-image's word for "no face": the sign changes all lie outside the mask
            if "No surface found" not in str(error):
                raise
            continue
        verts[:, 0] += start
        vertices.append(verts)
        faces.append(tris + count)
        count += len(verts)
    if not faces:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    vertices, inverse = np.unique(np.concatenate(vertices), axis=0, return_inverse=True)
    return vertices, inverse.reshape(-1)[np.concatenate(faces)]


def facing_faces(verts: np.ndarray, faces: np.ndarray, seen: torch.Tensor, keyframes, trajectory) -> np.ndarray:
    """Faces whose vertices (two of three or all) face some camera that saw the surface there (the keyframes
    of the 8 nearest depth points). Marching cubes winds each face toward rising TSDF, out of the solid;
    behind an observed surface the TSDF is unconstrained, and where the decoder lets it rise back to
    positive, marching cubes finds a second, ghost surface that faces away from every such camera. The test
    is local to the face's cube: where drifted poses doubled a surface, both copies face the cameras and
    stay, and only the ghost crossing between them goes."""
    normals = torch.from_numpy(trimesh.Trimesh(verts, faces, process=False).vertex_normals.copy()).float()
    points = torch.from_numpy(verts).float()
    toward = viewers(points, seen, keyframes, trajectory) - points[:, None]
    facing = ((toward * normals[:, None]).sum(2) > 0).any(dim=1).numpy()
    return faces[facing[faces].sum(1) >= 2]


def extract_mesh(state: SLAMState, voxel: float = 0.02, observed_radius: float | None = None,
                 chunk: int = 65536, ghosts: str = "keep", slab: int = SLAB) -> MapMesh:
    """Mesh the zero level set of the state's TSDF where its keyframes observed the scene.

    Args:
        voxel: grid spacing in metres (the reference code uses 0.01-0.02 m; 0.02-0.04 m suits a CPU).
        observed_radius: how far from a keyframe depth point a voxel still counts as observed
            (default: half the renderer's truncation, at least 2 voxels); it must also lie in some keyframe's
            frustum.
        chunk: points per field query.
        ghosts: ``drop`` the faces that face away from the cameras that saw the surface (:func:`facing_faces`)
            or ``keep`` them. Since the cube mask reads as scikit-image does (:func:`whole_cubes`) such faces
            are about 1 % of a mesh's area (synthetic room, ground-truth poses, exact depth: 27.9 -> 27.6 m2,
            accuracy 0.65 -> 0.64 cm, ratio < 5 cm 98.35 -> 98.22 %), so meshes keep them unless asked.
        slab: grid nodes along x per marching-cubes call (:func:`slab_marching_cubes`).
    """
    scene, keyframes, trajectory = state.scene, state.keyframes, state.trajectory
    if ghosts not in ("drop", "keep"):
        raise DataError(f"ghosts must be 'drop' or 'keep', got {ghosts!r}")
    if not len(scene.multimap):
        raise DataError("the map has no sub-map yet: nothing to mesh")
    was_training = scene.training
    scene.eval()
    try:
        origin, shape = _grid(scene, voxel)
        # Half the truncation: the TSDF is unconstrained further behind a surface, where the decoder can put a
        # second, ghost zero crossing (measured on the synthetic room: 92 % of faces seen with the full
        # truncation, 96 % with half).
        radius = observed_radius or scene.renderer.truncation / 2
        seen = keyframe_points(keyframes, trajectory)
        linear = observed_nodes(seen, origin, voxel, shape, radius)
        points = origin + voxel * torch.stack(torch.unravel_index(linear, shape), dim=1).float()
        inside = (scene.multimap.route(points) >= 0) & in_some_frustum(points, keyframes, trajectory)
        linear, points = linear[inside], points[inside]
        verts, faces = slab_marching_cubes(linear, _query(scene, points, chunk, colour=False).cpu(), shape, slab)
        if not len(faces):
            return MapMesh(trimesh.Trimesh(), {})
        verts = origin.numpy() + voxel * verts
        if ghosts == "drop":
            faces = facing_faces(verts, faces, seen, keyframes, trajectory)
            used = np.unique(faces)
            verts, faces = verts[used], np.searchsorted(used, faces)
            if not len(faces):
                return MapMesh(trimesh.Trimesh(), {})
        colour = _query(scene, torch.from_numpy(verts).float(), chunk, colour=True).clamp(0, 1).cpu().numpy()
        rgba = np.concatenate([np.round(colour * 255), np.full((len(verts), 1), 255)], 1).astype(np.uint8)
        merged = trimesh.Trimesh(verts, faces, vertex_colors=rgba, process=False)
        owner = scene.multimap.route(torch.tensor(merged.triangles_center, dtype=torch.float32)).numpy()
        parts = {}
        for k in range(len(scene.multimap)):
            chosen = np.flatnonzero(owner == k)
            if len(chosen):
                parts[k] = merged.submesh([chosen], append=True)
        return MapMesh(merged, parts)
    finally:
        scene.train(was_training)
