"""How far a sample in front of a measured surface is from it, per unit of depth along its ray.

The losses' TSDF targets are the depth gap d - z along the ray (the "projective" distance). A sample that gap in
front of a surface seen at angle theta from its normal is only (d - z) |n . r| from the surface's tangent plane
(r the pixel's direction with unit camera-z). Views from different angles then ask the field for different
values at the same point, and a pose that trades the disagreement off drifts (docs/measurements.md, "Normal
targets"). This module gives |n . r| per pixel, with normals from the depth image itself.
"""

from __future__ import annotations

import torch

from mute_slam.structures import Camera

STEP = 2  # pixels either side for the normal's finite differences: at one pixel the sensor noise dominates
FLOOR = 0.2  # grazing views (theta > 78 degrees) keep a fifth of the projective gap: their normals are least sure
JUMP = 0.05  # inverse depth this far off linear across the stencil (a fraction of the centre's) is an edge


def surface_incidence(depth: torch.Tensor, camera: Camera, uv: torch.Tensor) -> torch.Tensor:
    """(N,) |n . r| at pixels ``uv`` (N, 2, column and row) of ``depth`` (H, W, metres, 0 = invalid), in
    [FLOOR, |r|].

    n is the unit normal of the back-projected depth image from central differences ``STEP`` pixels apart.
    Pixels whose four neighbours are not all inside the image, valid and on one plane with them get 1, the
    projective gap. On a plane inverse depth is linear in the pixel coordinates, so a neighbour pair whose
    inverse depths' mean misses the centre's by more than ``JUMP`` of it straddles an edge (a depth ratio
    test would reject the grazing views, whose depth changes fastest across the image).
    """
    h, w = depth.shape
    u, v = uv[:, 0].long(), uv[:, 1].long()
    inside = (u >= STEP) & (u < w - STEP) & (v >= STEP) & (v < h - STEP)
    u, v = u.clamp(STEP, w - 1 - STEP), v.clamp(STEP, h - 1 - STEP)

    def point(du: int, dv: int) -> tuple[torch.Tensor, torch.Tensor]:
        z = depth[v + dv, u + du]
        x, y = (u + du - camera.cx) / camera.fx, (v + dv - camera.cy) / camera.fy
        return torch.stack([x * z, y * z, z], dim=-1), z

    centre = depth[v, u]
    (left, zl), (right, zr), (up, zu), (down, zd) = (point(-STEP, 0), point(STEP, 0), point(0, -STEP),
                                                     point(0, STEP))
    near = inside & (centre > 0) & (zl > 0) & (zr > 0) & (zu > 0) & (zd > 0)
    inverse = 1 / centre.clamp_min(1e-6)
    for a, b in ((zl, zr), (zu, zd)):
        near &= (0.5 / a.clamp_min(1e-6) + 0.5 / b.clamp_min(1e-6) - inverse).abs() <= JUMP * inverse
    normal = torch.nn.functional.normalize(torch.linalg.cross(right - left, down - up, dim=-1), dim=-1)
    rays = torch.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, torch.ones_like(centre)], dim=-1)
    cosine = (normal * rays).sum(-1).abs().clamp_min(FLOOR)
    return torch.where(near, cosine, torch.ones_like(cosine))
