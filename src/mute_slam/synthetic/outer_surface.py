"""The surface of a union of solids: the part of each solid's surface that lies outside every other solid.

A scene is built from overlapping primitives (a box stands on the floor slab, wall slabs cross at the
corners, legs carry the table top). Their meshes put together also hold the faces between solids (the floor
under a box, the box's bottom): no camera can see them, yet the evaluation's culling keeps those within 6 cm
behind a recorded depth, so they counted as holes of every reconstruction (about 5 % of the room's culled
ground truth, and 94 % of what a run with ground-truth poses missed). Replica's ground truth is a scanned
surface, which has no such faces.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch


PROBE = 1e-3  # how far outside a surface point its "is this covered" test looks, in metres


def box_faces(lo: np.ndarray, hi: np.ndarray, box: int) -> np.ndarray:
    """(F, 3, 3) the surface of axis-aligned box ``box`` of boxes ``lo``, ``hi`` (B, 3) outside every other
    box, exactly: each face is cut along the other boxes' sides into rectangles, and those whose middle lies
    (``PROBE`` outside the face) inside another box are dropped. Wound so that normals point outward."""
    triangles = []
    for axis in range(3):
        inplane = [(axis + 1) % 3, (axis + 2) % 3]  # (u, v): cyclic after the normal's axis, so u x v = +axis
        start, end = lo[box, inplane], hi[box, inplane]
        for sign, plane in ((-1.0, lo[box, axis]), (1.0, hi[box, axis])):
            probe = plane + sign * PROBE
            cover = (lo[:, axis] < probe) & (hi[:, axis] > probe)
            cover &= ((lo[:, inplane] < end) & (hi[:, inplane] > start)).all(1)
            cover[box] = False
            covers = lo[cover][:, inplane], hi[cover][:, inplane]  # (C, 2) each, in the face's (u, v)
            cuts = [np.unique(np.clip(np.concatenate([[start[i], end[i]], covers[0][:, i], covers[1][:, i]]),
                                      start[i], end[i])) for i in range(2)]
            low = np.stack([g.ravel() for g in np.meshgrid(cuts[0][:-1], cuts[1][:-1], indexing="ij")], 1)
            high = np.stack([g.ravel() for g in np.meshgrid(cuts[0][1:], cuts[1][1:], indexing="ij")], 1)
            middle = (low + high)[:, None] / 2
            hidden = ((middle > covers[0][None]) & (middle < covers[1][None])).all(2).any(1)
            low, high = low[~hidden], high[~hidden]
            corners = np.zeros((len(low), 4, 3))
            corners[..., axis] = plane
            for n, (a, b) in enumerate(((low[:, 0], low[:, 1]), (high[:, 0], low[:, 1]), (high[:, 0], high[:, 1]),
                                        (low[:, 0], high[:, 1]))):
                corners[:, n, inplane[0]], corners[:, n, inplane[1]] = a, b
            order = [0, 1, 2, 0, 2, 3] if sign > 0 else [0, 2, 1, 0, 3, 2]
            triangles.append(corners[:, order].reshape(-1, 3, 3))
    return np.concatenate(triangles)


def outer_triangles(triangles: np.ndarray, normals: np.ndarray, others: np.ndarray,
                    distances: Callable[[torch.Tensor], torch.Tensor], aabbs: np.ndarray,
                    min_edge: float = 0.005) -> np.ndarray:
    """(F', 3, 3) the parts of the surface ``triangles`` (F, 3, 3) of a solid, with outward ``normals``
    (F, 3), that lie outside every solid flagged in ``others`` (P,); ``distances`` gives the (N, P) signed
    distance of points to each solid, ``aabbs`` (P, 2, 3) their bounds.

    A triangle is probed ``PROBE`` outside itself. It is kept if no flagged solid can reach into the probe
    triangle: the solid's bounds do not overlap the probe's (touching is not overlapping: a cylinder standing
    on the floor), or the solid is farther from the probe's centre than its corners are. With all three probe
    corners inside one flagged solid it is dropped (solids are convex, so the whole probe triangle is inside).
    Otherwise it is split in four, down to edges of ``min_edge``, where its centre's probe decides. So a
    boundary is placed within ``min_edge``.
    """
    lower, upper = aabbs[others, 0], aabbs[others, 1]
    kept = []
    while len(triangles):
        probes = triangles + PROBE * normals[:, None]
        centres = probes.mean(1)
        reach = np.linalg.norm(probes - centres[:, None], axis=2).max(1)
        lo, hi = probes.min(1), probes.max(1)
        near = ((lo[:, None] < upper[None] - 1e-6) & (hi[:, None] > lower[None] + 1e-6)).all(2)
        near &= _distances(distances, centres, others) <= reach[:, None]
        near = near.any(1)
        kept.append(triangles[~near])
        triangles, normals, probes, centres = triangles[near], normals[near], probes[near], centres[near]
        inside = _distances(distances, probes.reshape(-1, 3), others).reshape(len(probes), 3, others.sum()) < 0
        undecided = ~inside.all(1).any(1)
        triangles, normals, centres = triangles[undecided], normals[undecided], centres[undecided]
        edges = np.linalg.norm(triangles - np.roll(triangles, 1, axis=1), axis=2).max(1)
        small = edges <= min_edge
        covered = (_distances(distances, centres[small], others) < 0).any(1)
        kept.append(triangles[small][~covered])
        triangles, normals = _split(triangles[~small]), np.repeat(normals[~small], 4, axis=0)
    return np.concatenate(kept) if kept else np.zeros((0, 3, 3))


def _distances(distances, points: np.ndarray, others: np.ndarray) -> np.ndarray:
    """(N, P') signed distance of each point to each of the solids flagged in ``others``."""
    return distances(torch.from_numpy(points).float()).numpy()[:, others]


def _split(triangles: np.ndarray) -> np.ndarray:
    """(4F, 3, 3): each triangle cut at its edge midpoints into four, wound as it was."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
    quarters = [np.stack(t, 1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
    return np.stack(quarters, 1).reshape(-1, 3, 3)
