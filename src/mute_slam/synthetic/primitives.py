"""Closed primitives of the synthetic scenes, each with vectorised ray intersection, SDF and a mesh.

All are solids seen from outside (rooms are built from wall slabs), so a ray's hit is its first entry
point. Boxes are axis-aligned; cylinders stand upright (axis = world z).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

_INF = float("inf")


def _nearest(distances: torch.Tensor) -> torch.Tensor:
    """(N,) the smallest of (N, K) distances; infinite where there are no primitives."""
    return distances.min(dim=1).values if distances.shape[1] else torch.full(distances.shape[:1], _INF)


@dataclass
class Hits:
    """First hits of R rays: parameter t (inf = miss), unit normal and primitive index (-1 = miss)."""

    t: torch.Tensor
    normal: torch.Tensor
    index: torch.Tensor

    @classmethod
    def empty(cls, rays: int) -> Hits:
        return cls(torch.full((rays,), _INF), torch.zeros(rays, 3), torch.full((rays,), -1, dtype=torch.long))

    def merge(self, other: Hits, index_map: torch.Tensor, rays: torch.Tensor | None = None) -> None:
        """Keep, per ray, the nearer of this and ``other``, whose primitive indices map to this batch's
        through ``index_map``; ``other`` may cover only the subset ``rays`` of this batch."""
        rays = torch.arange(self.t.shape[0]) if rays is None else rays
        closer = other.t < self.t[rays]
        chosen = rays[closer]
        self.t[chosen] = other.t[closer]
        self.normal[chosen] = other.normal[closer]
        self.index[chosen] = index_map[other.index[closer]]


@dataclass
class Boxes:
    """Axis-aligned boxes: ``lo`` and ``hi`` corners, (B, 3) each."""

    lo: torch.Tensor
    hi: torch.Tensor

    def __len__(self) -> int:
        return self.lo.shape[0]

    def subset(self, keep: torch.Tensor) -> Boxes:
        return Boxes(self.lo[keep], self.hi[keep])

    def aabbs(self) -> torch.Tensor:
        """(B, 2, 3) bounding boxes ``[min; max]``."""
        return torch.stack([self.lo, self.hi], dim=1)

    def intersect(self, origins: torch.Tensor, directions: torch.Tensor) -> Hits:
        hits = Hits.empty(origins.shape[0])
        if not len(self):
            return hits
        inv = 1.0 / torch.where(directions == 0, torch.full_like(directions, 1e-12), directions)
        # Slab test, one axis at a time on (R, B) tensors (reductions over a trailing axis of 3 are slow).
        # With one shared origin (a pinhole camera), (lo - o) is per box and each slab costs one product.
        shared = origins.shape[0] == 1 or bool((origins == origins[:1]).all())
        o = origins[:1] if shared else origins
        t_near = t_far = None
        for a in range(3):
            lo, hi = self.lo[None, :, a] - o[:, a : a + 1], self.hi[None, :, a] - o[:, a : a + 1]
            positive = inv[:, a : a + 1] >= 0
            near = torch.where(positive, lo, hi) * inv[:, a : a + 1]
            far = torch.where(positive, hi, lo) * inv[:, a : a + 1]
            t_near = near if t_near is None else torch.maximum(t_near, near)
            t_far = far if t_far is None else torch.minimum(t_far, far)
        t_near = torch.where((t_near <= t_far) & (t_near > 1e-6), t_near, _INF)
        t, box = t_near.min(dim=1)
        # The face hit is the slab whose entry is latest, found for the chosen box only.
        lo, hi = self.lo[box], self.hi[box]
        near = torch.minimum((lo - origins) * inv, (hi - origins) * inv)
        axis = near.argmax(dim=1, keepdim=True)
        normal = torch.zeros_like(origins).scatter_(1, axis, -torch.sign(directions.gather(1, axis)))
        hits.t, hits.normal = t, normal
        hits.index = torch.where(torch.isfinite(t), box, -1)
        return hits

    def sdf(self, points: torch.Tensor) -> torch.Tensor:
        """(N,) signed distance to the nearest box."""
        return _nearest(self.distances(points))

    def distances(self, points: torch.Tensor) -> torch.Tensor:
        """(N, B) signed distance to each box."""
        centre, half = (self.lo + self.hi) / 2, (self.hi - self.lo) / 2
        q = (points[:, None] - centre[None]).abs() - half[None]
        return q.clamp_min(0).norm(dim=-1) + q.max(dim=-1).values.clamp_max(0)

    def meshes(self) -> list:
        import trimesh

        out = []
        for lo, hi in zip(self.lo.tolist(), self.hi.tolist()):
            box = trimesh.creation.box(extents=np.subtract(hi, lo))
            box.apply_translation(np.add(hi, lo) / 2)
            out.append(box)
        return out


@dataclass
class Cylinders:
    """Upright cylinders: ``centre`` (C, 2) in xy, ``radius`` (C,), ``z`` (C, 2) bottom and top."""

    centre: torch.Tensor
    radius: torch.Tensor
    z: torch.Tensor
    sections: int = 256

    def __len__(self) -> int:
        return self.centre.shape[0]

    def subset(self, keep: torch.Tensor) -> Cylinders:
        return Cylinders(self.centre[keep], self.radius[keep], self.z[keep], self.sections)

    def aabbs(self) -> torch.Tensor:
        r = self.radius[:, None]
        lo = torch.cat([self.centre - r, self.z[:, :1]], dim=1)
        hi = torch.cat([self.centre + r, self.z[:, 1:]], dim=1)
        return torch.stack([lo, hi], dim=1)

    def intersect(self, origins: torch.Tensor, directions: torch.Tensor) -> Hits:
        hits = Hits.empty(origins.shape[0])
        if not len(self):
            return hits
        ox = origins[:, 0:1] - self.centre[None, :, 0]  # (R, C)
        oy = origins[:, 1:2] - self.centre[None, :, 1]
        dx, dy, dz, oz = directions[:, 0:1], directions[:, 1:2], directions[:, 2:3], origins[:, 2:3]
        r2 = self.radius[None] ** 2
        a = (dx * dx + dy * dy).clamp_min(1e-12)
        b = 2 * (ox * dx + oy * dy)
        c = ox * ox + oy * oy - r2
        disc = b * b - 4 * a * c
        t_side = (-b - disc.clamp_min(0).sqrt()) / (2 * a)
        z_side = oz + t_side * dz
        side_ok = (disc >= 0) & (t_side > 1e-6) & (z_side >= self.z[None, :, 0]) & (z_side <= self.z[None, :, 1])
        best = torch.where(side_ok, t_side, _INF)
        kind = torch.zeros_like(best, dtype=torch.long)
        dz = torch.where(dz == 0, torch.full_like(dz, 1e-12), dz)
        for cap in (0, 1):
            t_cap = (self.z[None, :, cap] - oz) / dz
            px, py = ox + t_cap * dx, oy + t_cap * dy
            t_cap = torch.where((t_cap > 1e-6) & (px * px + py * py <= r2), t_cap, _INF)
            kind = torch.where(t_cap < best, cap + 1, kind)
            best = torch.minimum(best, t_cap)
        t, cyl = best.min(dim=1)
        kind = kind.gather(1, cyl[:, None]).squeeze(1)
        point = origins + t.nan_to_num(posinf=0.0)[:, None] * directions
        radial = torch.nn.functional.pad(point[:, :2] - self.centre[cyl], (0, 1))
        radial = torch.nn.functional.normalize(radial, dim=-1)
        cap_normal = torch.zeros_like(radial)
        cap_normal[:, 2] = torch.where(kind == 1, -1.0, 1.0)
        hits.t = t
        hits.normal = torch.where((kind == 0)[:, None], radial, cap_normal)
        hits.index = torch.where(torch.isfinite(t), cyl, -1)
        return hits

    def sdf(self, points: torch.Tensor) -> torch.Tensor:
        return _nearest(self.distances(points))

    def distances(self, points: torch.Tensor) -> torch.Tensor:
        """(N, C) signed distance to each cylinder."""
        radial = (points[:, None, :2] - self.centre[None]).norm(dim=-1) - self.radius[None]
        mid, half = self.z.mean(-1), (self.z[:, 1] - self.z[:, 0]) / 2
        axial = (points[:, None, 2] - mid[None]).abs() - half[None]
        q = torch.stack([radial, axial], dim=-1)
        return q.clamp_min(0).norm(dim=-1) + q.max(dim=-1).values.clamp_max(0)

    def meshes(self) -> list:
        import trimesh

        out = []
        for (x, y), r, (z0, z1) in zip(self.centre.tolist(), self.radius.tolist(), self.z.tolist()):
            # Vertices on the true circle and chords between them; the renderer intersects the circle, so
            # the mesh lies within r (1 - cos(pi / sections)) of it (0.015 mm for r = 0.2 m, 256 sections).
            cyl = trimesh.creation.cylinder(radius=r, height=z1 - z0, sections=self.sections)
            cyl.apply_translation([x, y, (z0 + z1) / 2])
            out.append(cyl)
        return out


@dataclass
class Spheres:
    """Spheres: ``centre`` (S, 3) and ``radius`` (S,)."""

    centre: torch.Tensor
    radius: torch.Tensor
    subdivisions: int = 5

    def __len__(self) -> int:
        return self.centre.shape[0]

    def subset(self, keep: torch.Tensor) -> Spheres:
        return Spheres(self.centre[keep], self.radius[keep], self.subdivisions)

    def aabbs(self) -> torch.Tensor:
        r = self.radius[:, None]
        return torch.stack([self.centre - r, self.centre + r], dim=1)

    def intersect(self, origins: torch.Tensor, directions: torch.Tensor) -> Hits:
        hits = Hits.empty(origins.shape[0])
        if not len(self):
            return hits
        o = origins[:, None] - self.centre[None]
        a = (directions * directions).sum(-1)[:, None]
        b = 2 * (o * directions[:, None]).sum(-1)
        c = (o * o).sum(-1) - self.radius[None] ** 2
        disc = b * b - 4 * a * c
        t_all = (-b - disc.clamp_min(0).sqrt()) / (2 * a)
        t_all = torch.where((disc >= 0) & (t_all > 1e-6), t_all, _INF)
        t, sphere = t_all.min(dim=1)
        point = origins + t.nan_to_num(posinf=0.0)[:, None] * directions
        hits.t = t
        hits.normal = torch.nn.functional.normalize(point - self.centre[sphere], dim=-1)
        hits.index = torch.where(torch.isfinite(t), sphere, -1)
        return hits

    def sdf(self, points: torch.Tensor) -> torch.Tensor:
        return _nearest(self.distances(points))

    def distances(self, points: torch.Tensor) -> torch.Tensor:
        """(N, S) signed distance to each sphere."""
        return (points[:, None] - self.centre[None]).norm(dim=-1) - self.radius[None]

    def meshes(self) -> list:
        import trimesh

        out = []
        for centre, r in zip(self.centre.tolist(), self.radius.tolist()):
            ball = trimesh.creation.icosphere(subdivisions=self.subdivisions, radius=r)
            ball.apply_translation(centre)
            out.append(ball)
        return out
