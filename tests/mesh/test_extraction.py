"""Mesh extraction on an analytic field: the surface where it should be, one copy across overlapping
sub-maps, nothing outside the observed region."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

from mute_slam.mesh import extract_mesh
from mute_slam.mesh.extraction import whole_cubes
from mute_slam.state import SLAMState
from mute_slam.structures import Camera, Frame
from mute_slam.system import MuteSLAM

WALL_Z = 2.0
TRUNCATION = 0.06


def plane_field(x: torch.Tensor):
    """TSDF of a wall at z = 2 facing a camera at the origin, and a colour that varies with x."""
    tsdf = ((WALL_Z - x[:, 2]) / TRUNCATION).clamp(-1, 1)
    rgb = torch.stack([(x[:, 0] + 2) / 4, torch.full_like(tsdf, 0.5), torch.full_like(tsdf, 0.25)], dim=1)
    return tsdf, rgb.clamp(0, 1)


@pytest.fixture
def system() -> SLAMState:
    state = MuteSLAM().state
    state.scene.field = plane_field  # the learned field replaced by the analytic one
    state.scene.multimap.add_submap(torch.tensor([[-1.0, -1.0, 1.0], [0.23, 1.0, 3.0]]))
    state.scene.multimap.add_submap(torch.tensor([[-0.21, -1.0, 1.0], [1.0, 1.0, 3.0]]))  # overlaps the first in x
    camera = Camera(64, 48, 40.0, 40.0, 31.5, 23.5)  # at 2 m it sees x in [-1.6, 1.6], y in [-1.2, 1.2]
    frame = Frame(0, torch.zeros(48, 64, 3), torch.full((48, 64), WALL_Z), camera, torch.eye(4))
    state.trajectory.record(frame, torch.eye(4))
    state.keyframes.add(frame)
    return state


def test_plane_is_meshed_once_across_overlapping_submaps(system):
    mesh = extract_mesh(system, voxel=0.05)
    vertices = mesh.merged.vertices
    assert len(mesh.merged.faces) > 500
    assert np.abs(vertices[:, 2] - WALL_Z).max() < 1e-4
    # Within both boxes (x, y in [-1, 1]): the whole 2 m x 2 m of wall they cover, up to its edges.
    assert np.isclose(mesh.merged.area, 4.0)
    assert np.all(np.abs(vertices[:, :2]) <= 1.0 + 1e-6)
    # No duplicate faces or vertices where the boxes overlap.
    assert len(np.unique(np.sort(mesh.merged.faces, axis=1), axis=0)) == len(mesh.merged.faces)
    assert len(np.unique(np.round(vertices, 6), axis=0)) == len(vertices)
    # The per-sub-map meshes split the same faces by owner (oldest wins: the first owns x < 0.23).
    assert set(mesh.submaps) == {0, 1}
    assert sum(len(p.faces) for p in mesh.submaps.values()) == len(mesh.merged.faces)
    assert mesh.submaps[0].triangles_center[:, 0].max() < 0.23 + 0.05
    assert mesh.submaps[1].triangles_center[:, 0].min() > 0.23 - 0.05
    # Normals face the camera; colours come from the colour field.
    assert (mesh.merged.face_normals[:, 2] < -0.99).all()
    red = mesh.merged.visual.vertex_colors[:, 0] / 255.0
    assert np.corrcoef(red, vertices[:, 0])[0, 1] > 0.99


def test_nothing_outside_the_observed_region(system):
    # The camera looks at only the left part of the wall now: x < -0.5 at 2 m.
    system.keyframes.keyframes[0].depth[system.keyframes.keyframes[0].uv[:, 0] >= 12] = 0.0
    kept = system.keyframes.keyframes[0].depth > 0
    kf = system.keyframes.keyframes[0]
    kf.uv, kf.rgb, kf.depth = kf.uv[kept], kf.rgb[kept], kf.depth[kept]
    mesh = extract_mesh(system, voxel=0.05)
    observed_x = ((12 - 31.5) / 40.0) * WALL_Z  # the right edge of the observed pixels, at the wall
    assert len(mesh.merged.faces) > 50
    assert mesh.merged.vertices[:, 0].max() < observed_x + 2 * 0.05 + 1e-6  # at most the 2-voxel band


def test_whole_cubes_needs_all_eight_corners():
    known = torch.ones(4, 4, 4, dtype=torch.bool)
    known[2, 2, 2] = False
    cubes = whole_cubes(known)
    assert not cubes[0].any() and not cubes[:, 0].any() and not cubes[:, :, 0].any()  # named by the highest corner
    for corner in [(2, 2, 2), (3, 3, 3), (2, 3, 2), (3, 2, 3)]:
        assert not cubes[corner]  # every cube touching the unknown node
    assert cubes[1, 1, 1] and int(cubes.sum()) == 27 - 8


def test_marching_cubes_meshes_every_whole_cube_and_nothing_next_to_an_unknown_node():
    """scikit-image names a masked cube by its highest corner: the mask must let through the cubes between
    known nodes, up to the last known plane, and none that reaches an unknown node, where the filler value (1)
    next to negative TSDF would make a false wall."""
    from skimage.measure import marching_cubes

    grid = torch.stack(torch.meshgrid(*[torch.arange(n, dtype=torch.float32) for n in (8, 6, 6)], indexing="ij"), -1)
    tsdf = (2.5 - grid[..., 2]).clamp(-1, 1)  # a plane at z = 2.5
    known = (grid[..., 0] >= 2) & (grid[..., 0] <= 6)
    volume = torch.where(known, tsdf, torch.ones(()))
    verts, faces, _, _ = marching_cubes(volume.numpy(), level=0.0, mask=whole_cubes(known).numpy())
    assert np.allclose(verts[:, 2], 2.5)  # no false wall at the unknown planes x = 0, 1 and 7
    assert verts[:, 0].min() == 2 and verts[:, 0].max() == 6  # and no whole cube left out
    assert np.isclose(trimesh.Trimesh(verts, faces).area, 4 * 5)


def ghost_field(x: torch.Tensor):
    """The wall at z = 2, but behind it (where no ray constrains the TSDF) the field rises back to positive,
    as a decoder may: a second zero crossing at z = 2.08, facing away from the camera."""
    tsdf, rgb = plane_field(x)
    behind = x[:, 2] > 2.04
    tsdf = torch.where(behind, ((x[:, 2] - 2.08) / TRUNCATION).clamp(-1, 1), tsdf)
    return tsdf, rgb


@pytest.mark.parametrize("ghosts", ["drop", "keep"])
def test_a_ghost_surface_behind_the_wall_is_dropped(system, ghosts):
    system.scene.field = ghost_field
    mesh = extract_mesh(system, voxel=0.02, observed_radius=0.1, ghosts=ghosts).merged
    z = mesh.vertices[:, 2]
    on_wall = np.abs(z - WALL_Z) < 1e-3
    assert on_wall.sum() > 1000
    if ghosts == "drop":
        assert on_wall.all()  # only the wall the camera saw
    else:
        assert (np.abs(z - 2.08) < 1e-3).sum() > 1000  # without the check, marching cubes meshes both


def doubled_field(x: torch.Tensor):
    """The wall twice, as drifted poses leave it: at z = 2.01 and again 4 cm behind, at 2.05, with the
    ghost crossing (TSDF rising from negative to positive) between them at 2.032."""
    z = x[:, 2]
    tsdf = torch.where(z < 2.021, 2.01 - z, torch.where(z < 2.041, z - 2.032, 2.05 - z))
    return (tsdf / TRUNCATION).clamp(-1, 1), plane_field(x)[1]


def test_both_copies_of_a_doubled_wall_stay_and_the_ghost_between_them_goes(system):
    # A step of one voxel toward the camera from the rear copy (2.05 -> 2.03) lands behind the ghost, in
    # negative TSDF: a free-space test there drops the rear copy; the faces' orientation does not.
    system.scene.field = doubled_field
    z = extract_mesh(system, voxel=0.02, observed_radius=0.1, ghosts="drop").merged.vertices[:, 2]
    assert (np.abs(z - 2.01) < 2e-3).sum() > 1000
    assert (np.abs(z - 2.049) < 2e-3).sum() > 1000
    assert not (np.abs(z - 2.031) < 5e-3).any()
    kept = extract_mesh(system, voxel=0.02, observed_radius=0.1, ghosts="keep").merged.vertices[:, 2]
    assert (np.abs(kept - 2.031) < 5e-3).sum() > 1000  # marching cubes did find the ghost


@pytest.mark.parametrize("radius", [0.01, 0.05])  # reach 2 (the floor) and 3 voxels
def test_observed_volume_is_the_cube_dilation_of_the_points(radius):
    """Against a second implementation: a (2 reach + 1)^3 max-pool over the whole volume."""
    from mute_slam.mesh.observed import observed_volume

    shape, voxel, origin = (23, 17, 9), 0.02, torch.tensor([-0.1, 0.2, 0.0])
    generator = torch.Generator().manual_seed(0)
    points = origin + (torch.rand(60, 3, generator=generator) * 1.3 - 0.15) * torch.tensor(shape) * voxel
    grid = torch.zeros(shape)
    index = torch.round((points - origin) / voxel).long()
    inside = ((index >= 0) & (index < torch.tensor(shape))).all(1)
    assert 0 < int(inside.sum()) < len(points)  # some points fall outside the grid and mark nothing
    grid[tuple(index[inside].T)] = 1.0
    reach = max(2, int(-(-radius // voxel)))
    expected = torch.nn.functional.max_pool3d(grid[None, None], 2 * reach + 1, stride=1, padding=reach)[0, 0] > 0
    assert torch.equal(observed_volume(points, origin, voxel, shape, radius), expected)


def test_slabs_give_the_mesh_of_one_call_over_the_whole_grid():
    """Against a second implementation: one marching-cubes call over the whole masked grid. A bumpy field with
    ambiguous cubes and unknown nodes; slabs of 3 node planes put 6 seams through it."""
    from skimage.measure import marching_cubes

    from mute_slam.mesh.extraction import slab_marching_cubes

    shape = (19, 11, 13)
    generator = torch.Generator().manual_seed(0)
    grid = torch.stack(torch.meshgrid(*[torch.arange(n, dtype=torch.float32) for n in shape], indexing="ij"), -1)
    tsdf = (torch.sin(grid[..., 0] * 0.9) + torch.cos(grid[..., 1] * 0.7) + 0.3 * torch.randn(shape, generator=generator)
            - grid[..., 2] * 0.1 + 0.5).clamp(-1, 1)
    known = torch.rand(shape, generator=generator) > 0.1
    volume = torch.where(known, tsdf, torch.ones(()))
    verts, faces, _, _ = marching_cubes(volume.numpy(), level=0.0, mask=whole_cubes(known).numpy())
    linear = known.reshape(-1).nonzero()[:, 0]
    slab_verts, slab_faces = slab_marching_cubes(linear, tsdf.reshape(-1)[linear], shape, slab=2)
    assert len(faces) > 300
    assert len(slab_verts) == len(np.unique(verts, axis=0))  # the seams' vertices merged, none lost

    # The same faces: every centroid of one within 1e-4 voxels of one of the other (Lewiner's interior vertices
    # come out a few float32 ulps apart), the same count and area.
    from scipy.spatial import cKDTree

    ours, theirs = verts[faces].mean(1), slab_verts[slab_faces].mean(1)
    assert len(ours) == len(theirs)
    assert cKDTree(ours).query(theirs)[0].max() < 1e-4 and cKDTree(theirs).query(ours)[0].max() < 1e-4
    assert np.isclose(trimesh.Trimesh(verts, faces).area, trimesh.Trimesh(slab_verts, slab_faces).area)


def test_a_slab_whose_sign_changes_all_lie_outside_the_mask_gives_no_face():
    """The final mesh of a run failed so (2026-12-24, the demo room at 10 mapping iterations): a slab held negative
    and positive known nodes, but no cube with eight known corners crossed zero; scikit-image raises then."""
    from mute_slam.mesh.extraction import slab_marching_cubes

    shape = (4, 6, 3)
    tsdf = torch.ones(shape)
    tsdf[:, :2] = -0.5  # a solid block at y = 0, 1; free space at y = 4, 5; y = 2, 3 unknown
    known = torch.ones(shape, dtype=torch.bool)
    known[:, 2:4] = False
    linear = known.reshape(-1).nonzero()[:, 0]
    verts, faces = slab_marching_cubes(linear, tsdf.reshape(-1)[linear], shape, slab=2)
    assert verts.shape == (0, 3) and faces.shape == (0, 3)

    known[:, 2] = True  # the plane y = 2 known (positive): the cubes between y = 1 and 2 now cross zero
    linear = known.reshape(-1).nonzero()[:, 0]
    verts, faces = slab_marching_cubes(linear, tsdf.reshape(-1)[linear], shape, slab=2)
    assert len(faces) > 0 and np.allclose(verts[:, 1], 1 + 1 / 3)
