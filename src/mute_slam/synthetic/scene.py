"""Procedural indoor scenes with exact geometry: a single ``room`` and a three-room ``apartment``.

World frame: metres, z up, floor at z = 0. Every scene is a union of closed primitives (wall slabs, floor,
ceiling and furniture), so its ground-truth mesh is exact up to the tessellation of curved surfaces
(below 0.1 mm), and it carries the path its camera follows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import torch

from mute_slam import native
from mute_slam.errors import DataError
from mute_slam.synthetic.outer_surface import box_faces, outer_triangles
from mute_slam.synthetic.primitives import Boxes, Cylinders, Hits, Spheres
from mute_slam.synthetic.texture import Material, pack_materials

SCENES = ("room", "apartment")
_RAYCAST_SOURCE = Path(__file__).with_name("raycast_cpu.cpp")
WALL = 0.1
HEIGHT = 2.7
DOOR_WIDTH, DOOR_HEIGHT = 1.0, 2.1


@dataclass
class Scene:
    """Primitives, their materials (boxes, then cylinders, then spheres) and the camera path.

    Args:
        name: scene name.
        boxes, cylinders, spheres: the primitives.
        materials: one per primitive, in the order above.
        path: (K, 2) xy control points of the camera path.
        closed: whether the path is a loop.
        look: ``sweep`` turns steadily (a room seen from its middle); ``along`` looks along the path.
        loop: (L, 2) xy control points of a closed tour that crosses itself and comes back to its start,
            seen looking along it (test data for loop closure: ``mute-slam synth --path loop``).
    """

    name: str
    boxes: Boxes
    cylinders: Cylinders
    spheres: Spheres
    materials: list[Material]
    path: np.ndarray
    closed: bool
    look: Literal["sweep", "along"]
    loop: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def material_table(self) -> torch.Tensor:
        """(M, 9) packed materials for :func:`mute_slam.synthetic.texture.shade` (built once)."""
        if "material_table" not in self.extra:
            self.extra["material_table"] = pack_materials(self.materials)
        return self.extra["material_table"]

    def _groups(self):
        offset = 0
        for group in (self.boxes, self.cylinders, self.spheres):
            yield group, offset
            offset += len(group)

    def raycast(self, origins: torch.Tensor, directions: torch.Tensor) -> Hits:
        """Nearest hit of each ray (R, 3) over all primitives."""
        hits = Hits.empty(origins.shape[0])
        for group, offset in self._groups():
            hits.merge(group.intersect(origins, directions), torch.arange(len(group)) + offset)
        return hits

    def cast_camera(self, pose: torch.Tensor, camera, backend: str = "auto") -> tuple[Hits, torch.Tensor]:
        """Hits and world directions (H*W, 3) of every pixel of a pinhole ``camera`` at ``pose`` (4, 4).

        Same result as :meth:`raycast`, faster: ``cpp`` is a compiled per-ray loop (``auto`` picks it on
        CPU when it builds); ``torch`` cuts the image into tiles and tests each tile only against the
        primitives whose bounding box projects onto it.
        """
        rotation, centre = pose[:3, :3], pose[:3, 3]
        directions = camera.pixel_directions().reshape(-1, 3) @ rotation.T
        if backend not in ("auto", "cpp", "torch"):
            raise DataError(f"unknown ray-casting backend {backend!r}; choose auto, cpp or torch")
        module = native.load_extension(_RAYCAST_SOURCE) if backend != "torch" else None
        if backend == "cpp" and module is None:
            raise RuntimeError(f"compiled ray caster unavailable: {native.failure(_RAYCAST_SOURCE)}")
        if module is not None:
            t, normal, index = module.raycast(
                centre[None], directions, self.boxes.lo, self.boxes.hi, self.cylinders.centre,
                self.cylinders.radius, self.cylinders.z, self.spheres.centre, self.spheres.radius,
            )
            return Hits(t, normal, index), directions
        return self._cast_tiles(rotation, centre, directions, camera), directions

    def _cast_tiles(self, rotation, centre, directions, camera, tiles: int = 2) -> Hits:
        hits = Hits.empty(directions.shape[0])
        groups = list(self._groups())
        boxes = torch.cat([g.aabbs() for g, _ in groups if len(g)])
        rects = _projected_rectangles(boxes, rotation, centre, camera)  # (K, 4) u0, u1, v0, v1; u0 > u1 = unseen
        u_edges = torch.linspace(0, camera.width, tiles + 1).long().tolist()
        v_edges = torch.linspace(0, camera.height, tiles + 1).long().tolist()
        for ty in range(tiles):
            for tx in range(tiles):
                u0, u1, v0, v1 = u_edges[tx], u_edges[tx + 1] - 1, v_edges[ty], v_edges[ty + 1] - 1
                overlap = (rects[:, 0] <= u1) & (rects[:, 1] >= u0) & (rects[:, 2] <= v1) & (rects[:, 3] >= v0)
                if not bool(overlap.any()):
                    continue
                rays = (torch.arange(v0, v1 + 1)[:, None] * camera.width + torch.arange(u0, u1 + 1)[None]).reshape(-1)
                for group, offset in groups:
                    keep = overlap[offset : offset + len(group)].nonzero().squeeze(1)
                    if keep.numel() == 0:
                        continue
                    sub = group.subset(keep).intersect(centre.expand(rays.shape[0], 3), directions[rays])
                    hits.merge(sub, keep + offset, rays)
        return hits

    def sdf(self, points: torch.Tensor) -> torch.Tensor:
        """(N,) signed distance from points (N, 3) to the nearest solid (negative inside one)."""
        return torch.stack([group.sdf(points) for group, _ in self._groups()]).min(dim=0).values

    def distances(self, points: torch.Tensor) -> torch.Tensor:
        """(N, P) signed distance from points (N, 3) to each solid, in material order."""
        return torch.cat([group.distances(points) for group, _ in self._groups()], dim=1)

    def mesh(self):
        """The ground-truth surface as one ``trimesh.Trimesh`` with per-face base colours: the surface of the
        union of the solids, without the faces one solid hides inside another (see
        :mod:`mute_slam.synthetic.outer_surface`)."""
        import trimesh

        aabbs = torch.cat([group.aabbs() for group, _ in self._groups()]).double().numpy()
        solids, boxes = np.arange(len(aabbs)), np.arange(len(aabbs)) < len(self.boxes)
        lo, hi = self.boxes.lo.double().numpy(), self.boxes.hi.double().numpy()
        # In material order: boxes cut against boxes exactly (then tested against the curved solids only),
        # the curved solids' own meshes tested against every other solid.
        surfaces = [box_faces(lo, hi, box) for box in range(len(self.boxes))]
        surfaces += [part.triangles for group in (self.cylinders, self.spheres) for part in group.meshes()]
        triangles, colours = [], []
        for solid, faces in enumerate(surfaces):
            normals = np.cross(faces[:, 1] - faces[:, 0], faces[:, 2] - faces[:, 0])
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            others = ~boxes if boxes[solid] else solids != solid
            outer = outer_triangles(faces, normals, others, self.distances, aabbs)
            triangles.append(outer)
            rgb = np.asarray(self.materials[solid].colour) * 255
            colours.append(np.tile(np.append(rgb, 255).astype(np.uint8), (len(outer), 1)))
        soup = np.concatenate(triangles)
        return trimesh.Trimesh(soup.reshape(-1, 3), np.arange(len(soup) * 3).reshape(-1, 3),
                               face_colors=np.concatenate(colours), process=True)


def _projected_rectangles(boxes: torch.Tensor, rotation, centre, camera) -> torch.Tensor:
    """(K, 4) pixel rectangles [u0, u1, v0, v1] covering the projections of boxes (K, 2, 3).

    A box behind the camera gets an empty rectangle (u0 > u1); one straddling the camera plane, whose
    projection is unbounded, gets the whole image.
    """
    bits = torch.tensor([[(c >> d) & 1 for d in range(3)] for c in range(8)])  # (8, 3)
    corners = torch.where(bits.bool()[None], boxes[:, 1:2], boxes[:, 0:1])  # (K, 8, 3)
    local = (corners - centre) @ rotation
    z = local[..., 2]
    safe = z.clamp_min(1e-3)
    u = camera.fx * local[..., 0] / safe + camera.cx
    v = camera.fy * local[..., 1] / safe + camera.cy
    rect = torch.stack([u.min(1).values - 1, u.max(1).values + 1, v.min(1).values - 1, v.max(1).values + 1], dim=1)
    rect = torch.stack([rect[:, 0].floor(), rect[:, 1].ceil(), rect[:, 2].floor(), rect[:, 3].ceil()], dim=1)
    whole = torch.tensor([0.0, camera.width - 1, 0.0, camera.height - 1])
    straddles = (z <= 1e-3).any(1) & (z > 0).any(1)
    rect = torch.where(straddles[:, None], whole, rect)
    behind = (z <= 0).all(1)
    return torch.where(behind[:, None], torch.tensor([1.0, 0.0, 1.0, 0.0]), rect)


class _Builder:
    """Collects primitives and materials while a scene is laid out."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.boxes: list[tuple[list[float], list[float], Material]] = []
        self.cylinders: list[tuple[list[float], float, list[float], Material]] = []
        self.spheres: list[tuple[list[float], float, Material]] = []

    def material(self, pattern: str = "noise", scale: float | None = None, contrast: float | None = None) -> Material:
        rng = self.rng
        colour = tuple(float(c) for c in 0.25 + 0.7 * rng.random(3))
        return Material(
            colour=colour,
            pattern=pattern,
            scale=float(scale if scale is not None else rng.uniform(1.5, 3.0)),
            contrast=float(contrast if contrast is not None else rng.uniform(0.45, 0.7)),
            seed=int(rng.integers(0, 2**31 - 1)),
        )

    def box(self, lo, hi, material: Material | None = None) -> None:
        self.boxes.append((list(lo), list(hi), material or self.material()))

    def cylinder(self, xy, radius, z, material: Material | None = None) -> None:
        self.cylinders.append((list(xy), radius, list(z), material or self.material()))

    def sphere(self, centre, radius, material: Material | None = None) -> None:
        self.spheres.append((list(centre), radius, material or self.material("noise", scale=4.0)))

    def wall(self, axis: int, at: float, start: float, end: float, doors=(), material: Material | None = None) -> None:
        """A wall slab perpendicular to ``axis`` (0 = x, 1 = y) at ``at``, spanning [start, end] on the
        other horizontal axis, with door openings (centre positions along the wall)."""
        material = material or self.material("noise", scale=1.2, contrast=0.6)
        cuts = sorted((c - DOOR_WIDTH / 2, c + DOOR_WIDTH / 2) for c in doors)
        edges = [start] + [v for cut in cuts for v in cut] + [end]
        for k in range(0, len(edges), 2):
            self._slab(axis, at, edges[k], edges[k + 1], 0.0, HEIGHT, material)
        for a, b in cuts:
            self._slab(axis, at, a, b, DOOR_HEIGHT, HEIGHT, material)

    def _slab(self, axis, at, a, b, z0, z1, material) -> None:
        if b - a <= 1e-6:
            return
        lo, hi = [0.0, 0.0, z0], [0.0, 0.0, z1]
        lo[axis], hi[axis] = at - WALL / 2, at + WALL / 2
        lo[1 - axis], hi[1 - axis] = a, b
        self.box(lo, hi, material)

    def floor_and_ceiling(self, lo_xy, hi_xy) -> None:
        lo = [lo_xy[0] - WALL, lo_xy[1] - WALL]
        hi = [hi_xy[0] + WALL, hi_xy[1] + WALL]
        self.box([*lo, -WALL], [*hi, 0.0], self.material("tiles", scale=2.0, contrast=0.5))
        self.box([*lo, HEIGHT], [*hi, HEIGHT + WALL], self.material("noise", scale=1.0, contrast=0.45))

    def table(self, centre_xy, size_xy) -> None:
        wood = self.material("stripes", scale=6.0, contrast=0.5)
        (cx, cy), (sx, sy) = centre_xy, size_xy
        self.box([cx - sx / 2, cy - sy / 2, 0.72], [cx + sx / 2, cy + sy / 2, 0.76], wood)
        for dx in (-1, 1):
            for dy in (-1, 1):
                x, y = cx + dx * (sx / 2 - 0.06), cy + dy * (sy / 2 - 0.06)
                self.box([x - 0.03, y - 0.03, 0.0], [x + 0.03, y + 0.03, 0.72], wood)

    def furnish(self, lo_xy, hi_xy, keep_clear=()) -> None:
        """Boxes, a cylinder and a sphere along the walls of the room [lo_xy, hi_xy], away from doors."""
        rng = self.rng
        (x0, y0), (x1, y1) = lo_xy, hi_xy

        def clear(x, y, r):
            return all(np.hypot(x - a, y - b) > r + 0.9 for a, b in keep_clear)

        placed = 0
        for _ in range(40):
            if placed >= 3:
                break
            w, d, h = rng.uniform(0.35, 0.8), rng.uniform(0.35, 0.7), rng.uniform(0.3, 1.3)
            side = rng.integers(4)
            if side == 0:
                x, y = x0 + WALL / 2 + w / 2 + 0.02, rng.uniform(y0 + 0.6, y1 - 0.6)
            elif side == 1:
                x, y = x1 - WALL / 2 - w / 2 - 0.02, rng.uniform(y0 + 0.6, y1 - 0.6)
            elif side == 2:
                x, y = rng.uniform(x0 + 0.6, x1 - 0.6), y0 + WALL / 2 + d / 2 + 0.02
            else:
                x, y = rng.uniform(x0 + 0.6, x1 - 0.6), y1 - WALL / 2 - d / 2 - 0.02
            if not clear(x, y, max(w, d) / 2) or any(
                abs(x - (lo[0] + hi[0]) / 2) < (w + hi[0] - lo[0]) / 2 + 0.1
                and abs(y - (lo[1] + hi[1]) / 2) < (d + hi[1] - lo[1]) / 2 + 0.1
                and 0.01 < hi[2] < HEIGHT - 0.5  # furniture only, not floor, ceiling or walls
                for lo, hi, _ in self.boxes
            ):
                continue
            self.box([x - w / 2, y - d / 2, 0.0], [x + w / 2, y + d / 2, h])
            placed += 1
            if placed == 1:
                self.sphere([x, y, h + 0.15], 0.15)
        corner = [(x0 + 0.45, y0 + 0.45), (x1 - 0.45, y0 + 0.45), (x0 + 0.45, y1 - 0.45), (x1 - 0.45, y1 - 0.45)]
        for cx, cy in rng.permutation(corner):
            if clear(cx, cy, 0.25):
                self.cylinder([cx, cy], float(rng.uniform(0.15, 0.25)), [0.0, float(rng.uniform(0.5, 1.6))])
                break

    def build(self, name, path, closed, look, loop, **extra) -> Scene:
        as_t = lambda rows: torch.tensor(rows, dtype=torch.float32).reshape(len(rows), -1)  # noqa: E731
        materials = [m for *_, m in self.boxes] + [m for *_, m in self.cylinders] + [m for *_, m in self.spheres]
        return Scene(
            name=name,
            boxes=Boxes(as_t([b[0] for b in self.boxes]), as_t([b[1] for b in self.boxes])),
            cylinders=Cylinders(
                as_t([c[0] for c in self.cylinders]).reshape(-1, 2),
                torch.tensor([c[1] for c in self.cylinders], dtype=torch.float32),
                as_t([c[2] for c in self.cylinders]).reshape(-1, 2),
            ),
            spheres=Spheres(
                as_t([s[0] for s in self.spheres]).reshape(-1, 3),
                torch.tensor([s[1] for s in self.spheres], dtype=torch.float32),
            ),
            materials=materials,
            path=np.asarray(path, dtype=np.float64),
            closed=closed,
            look=look,
            loop=np.asarray(loop, dtype=np.float64),
            extra=extra,
        )


def build_room(seed: int = 0) -> Scene:
    """One room of about 5 x 4 x 2.7 m with a table, boxes, a cylinder and spheres along the walls."""
    b = _Builder(np.random.default_rng(seed))
    width, depth = 5.0 + b.rng.uniform(-0.3, 0.3), 4.0 + b.rng.uniform(-0.3, 0.3)
    b.floor_and_ceiling((0.0, 0.0), (width, depth))
    for axis, at, length in ((0, 0.0, depth), (0, width, depth), (1, 0.0, width), (1, depth, width)):
        b.wall(axis, at - WALL / 2 if at == 0.0 else at + WALL / 2, -WALL, length + WALL)
    table_x = b.rng.uniform(1.4, width - 1.4)
    b.table((table_x, depth - 0.55), (1.3, 0.8))
    b.sphere([table_x + 0.3, depth - 0.5, 0.76 + 0.12], 0.12)
    b.furnish((0.0, 0.0), (width, depth), keep_clear=[(table_x, depth - 0.55)])
    angles = np.linspace(0, 2 * np.pi, 9)[:-1]
    centre = np.array([width / 2, depth / 2])
    path = centre + np.stack([(width / 2 - 1.6) * np.cos(angles), (depth / 2 - 1.4) * np.sin(angles)], 1)
    t = np.linspace(0, 2 * np.pi, 13)[:-1]  # a figure eight about the middle, crossing there
    loop = centre + np.stack([(width / 2 - 1.1) * np.sin(t), 1.6 * np.sin(t) * np.cos(t)], 1)
    return b.build("room", path, closed=True, look="sweep", loop=loop, size=(width, depth))


def build_apartment(seed: int = 0) -> Scene:
    """Three rooms joined by doorways, about 9.5 x 8 m: A and B side by side, C behind B."""
    b = _Builder(np.random.default_rng(seed))
    floor = b.material("tiles", scale=2.0, contrast=0.5)
    ceiling = b.material("noise", scale=1.0, contrast=0.45)
    for lo, hi in (((0.0, 0.0), (4.5, 4.0)), ((4.5, 0.0), (9.5, 8.0))):
        b.box([lo[0] - WALL, lo[1] - WALL, -WALL], [hi[0] + WALL, hi[1] + WALL, 0.0], floor)
        b.box([lo[0] - WALL, lo[1] - WALL, HEIGHT], [hi[0] + WALL, hi[1] + WALL, HEIGHT + WALL], ceiling)
    door_ab, door_bc = (4.5, 2.0), (7.0, 4.0)
    b.wall(1, -WALL / 2, -WALL, 9.5 + WALL)  # south
    b.wall(0, -WALL / 2, 0.0, 4.0)  # west of A
    b.wall(1, 4.0 + WALL / 2, -WALL, 4.5 - WALL / 2)  # north of A
    b.wall(0, 4.5, 0.0, 4.0, doors=[door_ab[1]])  # A | B
    b.wall(0, 4.5, 4.0 - WALL / 2, 8.0 + WALL)  # west of C
    b.wall(1, 4.0, 4.5 + WALL / 2, 9.5 - WALL / 2, doors=[door_bc[0]])  # B | C
    b.wall(0, 9.5 + WALL / 2, -WALL, 8.0 + WALL)  # east of B and C
    b.wall(1, 8.0 + WALL / 2, 4.5, 9.5 + WALL)  # north of C
    b.table((2.2, 3.45), (1.2, 0.7))
    b.furnish((0.0, 0.0), (4.5, 4.0), keep_clear=[door_ab, (2.2, 3.45)])
    b.furnish((4.5, 0.0), (9.5, 4.0), keep_clear=[door_ab, door_bc])
    b.furnish((4.5, 4.0), (9.5, 8.0), keep_clear=[door_bc])
    path = [(1.6, 1.6), (2.6, 2.3), (3.6, 2.0), (4.5, 2.0), (5.6, 2.0), (6.8, 1.7), (7.6, 2.5), (7.0, 4.0),
            (7.0, 5.3), (7.9, 6.4), (6.5, 6.9), (5.8, 5.8)]
    # A to C and back: a turn in C, back through both doorways on their other side, crossing the way out in
    # A and B, and round to the start.
    loop = [(1.6, 1.6), (2.6, 2.2), (3.6, 2.05), (4.5, 2.15), (5.6, 1.9), (6.8, 1.6), (7.6, 2.4), (7.2, 4.0),
            (7.3, 5.3), (7.9, 6.4), (6.5, 6.9), (5.7, 6.0), (6.4, 5.0), (6.8, 4.0), (6.2, 2.9), (5.5, 2.2),
            (4.5, 1.85), (3.5, 2.4), (2.4, 2.6), (1.3, 2.5)]
    return b.build("apartment", path, closed=False, look="along", loop=loop, size=(9.5, 8.0))


def build_scene(name: str, seed: int = 0) -> Scene:
    """The scene called ``name`` (one of :data:`SCENES`)."""
    if name == "room":
        return build_room(seed)
    if name == "apartment":
        return build_apartment(seed)
    raise DataError(f"unknown synthetic scene {name!r}; choose one of {', '.join(SCENES)}")
