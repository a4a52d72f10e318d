"""An independent NumPy reprojection check: frame i's depth, moved by the poses into frame j, against j's depth."""

from __future__ import annotations

import numpy as np


def reprojection_error(frame_i, frame_j, pose_i: np.ndarray, pose_j: np.ndarray, step: int = 4) -> float:
    """Median |z_projected - z_measured| in metres over frame i's valid pixels that land on valid pixels of j."""
    cam_i, cam_j = frame_i.camera, frame_j.camera
    depth_i, depth_j = frame_i.depth.numpy(), frame_j.depth.numpy()
    v, u = np.mgrid[0 : cam_i.height : step, 0 : cam_i.width : step]
    z = depth_i[v, u]
    ok = z > 0
    u, v, z = u[ok], v[ok], z[ok]
    points = np.stack([(u - cam_i.cx) / cam_i.fx * z, (v - cam_i.cy) / cam_i.fy * z, z, np.ones_like(z)])
    in_j = np.linalg.inv(pose_j) @ pose_i @ points
    front = in_j[2] > 0.05
    x, y, zj = in_j[0, front], in_j[1, front], in_j[2, front]
    uj = np.round(x / zj * cam_j.fx + cam_j.cx).astype(int)
    vj = np.round(y / zj * cam_j.fy + cam_j.cy).astype(int)
    inside = (uj >= 0) & (uj < cam_j.width) & (vj >= 0) & (vj < cam_j.height)
    measured = depth_j[vj[inside], uj[inside]]
    valid = measured > 0
    assert valid.sum() > 100, "too few overlapping pixels to compare"
    return float(np.median(np.abs(zj[inside][valid] - measured[valid])))
