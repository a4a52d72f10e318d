"""Pose-graph optimisation over keyframe poses (loop closure): SciPy's robust non-linear least squares.

Each node is a camera-to-world pose; each edge a measured relative pose ``Z_ij = T_i^-1 T_j`` (odometry from
tracking between consecutive keyframes, or a verified loop). The residual of an edge is the rotation vector
and translation of ``Z_ij^-1 T_i^-1 T_j``, scaled by the edge's standard deviations; SciPy's
``least_squares`` (trust-region reflective, sparse finite-difference Jacobian) minimises their robust sum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import lil_matrix
from scipy.spatial.transform import Rotation


@dataclass
class Edge:
    """Args:
        i, j: node indices.
        measured: (4, 4) node ``j``'s pose in node ``i``'s frame.
        sigma_translation: standard deviation of the translation in metres.
        sigma_rotation: standard deviation of the rotation in radians.
    """

    i: int
    j: int
    measured: np.ndarray
    sigma_translation: float = 0.01
    sigma_rotation: float = 0.01


def residuals(poses: np.ndarray, edges: list[Edge]) -> np.ndarray:
    """(E, 6) whitened residuals: rotation vector then translation of each edge's error."""
    i = np.array([e.i for e in edges])
    j = np.array([e.j for e in edges])
    measured = np.stack([e.measured for e in edges])
    r_i, r_j, r_z = (Rotation.from_matrix(m[:, :3, :3]) for m in (poses[i], poses[j], measured))
    # relative = T_i^-1 T_j, error = Z^-1 relative
    relative_r = r_i.inv() * r_j
    relative_t = r_i.inv().apply(poses[j, :3, 3] - poses[i, :3, 3])
    error_r = r_z.inv() * relative_r
    error_t = r_z.inv().apply(relative_t - measured[:, :3, 3])
    sigma = np.array([[e.sigma_rotation] * 3 + [e.sigma_translation] * 3 for e in edges])
    return np.concatenate([error_r.as_rotvec(), error_t], axis=1) / sigma


def _apply(poses: np.ndarray, delta: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Poses with ``delta`` (F, 6: rotation vector, translation, in the world frame) applied to the free nodes."""
    out = poses.copy()
    rotation = Rotation.from_rotvec(delta[:, :3])
    out[free, :3, :3] = (rotation * Rotation.from_matrix(poses[free, :3, :3])).as_matrix()
    out[free, :3, 3] = poses[free, :3, 3] + delta[:, 3:]
    return out


def optimise(poses: np.ndarray, edges: list[Edge], fixed: int = 0, robust_scale: float = 3.0,
             max_iterations: int = 100) -> np.ndarray:
    """Poses (N, 4, 4) that best agree with ``edges``; node ``fixed`` stays where it is (the gauge).

    The loss is Huber's with its corner at ``robust_scale`` standard deviations: a wrong loop edge pulls
    linearly, not quadratically."""
    poses = np.asarray(poses, dtype=np.float64)
    if not edges or len(poses) < 2:
        return poses.copy()
    free = np.array([k for k in range(len(poses)) if k != fixed])
    column = {node: 6 * n for n, node in enumerate(free)}
    sparsity = lil_matrix((6 * len(edges), 6 * len(free)), dtype=int)
    for row, edge in enumerate(edges):
        for node in (edge.i, edge.j):
            if node in column:
                sparsity[6 * row : 6 * row + 6, column[node] : column[node] + 6] = 1

    def fun(x):
        return residuals(_apply(poses, x.reshape(-1, 6), free), edges).ravel()

    solution = least_squares(fun, np.zeros(6 * len(free)), jac_sparsity=sparsity, loss="huber",
                             f_scale=robust_scale, x_scale=1.0, method="trf", max_nfev=max_iterations)
    return _apply(poses, solution.x.reshape(-1, 6), free)
