"""Synthetic scenes: exact depth against the exported mesh, multi-view consistency, determinism."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

from mute_slam.structures import Camera
from mute_slam.synthetic.render import DEFAULT_CAMERA, render_frame
from mute_slam.synthetic.scene import build_scene
from mute_slam.synthetic.sensor import SensorModel
from mute_slam.synthetic.trajectory import camera_path, lap_frames

CAMERA = DEFAULT_CAMERA.scaled(160, 120)


def _backproject(depth: torch.Tensor, pose: torch.Tensor, camera: Camera) -> torch.Tensor:
    """World points (H*W, 3) of a depth image (0s kept, at the camera centre)."""
    rays = camera.pixel_directions().reshape(-1, 3) * depth.reshape(-1, 1)
    return rays @ pose[:3, :3].T + pose[:3, 3]


@pytest.mark.parametrize("name", ["room", "apartment"])
def test_depth_equals_ray_cast_distance_to_the_exported_mesh(name):
    scene = build_scene(name, seed=1)
    pose = torch.tensor(camera_path(scene, 120, seed=1)[100], dtype=torch.float32)
    _, depth = render_frame(scene, pose, CAMERA)
    exported = scene.mesh()
    mesh = trimesh.Trimesh(np.asarray(exported.vertices), np.asarray(exported.faces), process=False)
    pixels = torch.randperm(CAMERA.width * CAMERA.height, generator=torch.Generator().manual_seed(0))[:1500]
    directions = (CAMERA.pixel_directions().reshape(-1, 3)[pixels] @ pose[:3, :3].T).double().numpy()
    origins = np.repeat(pose[:3, 3].double().numpy()[None], len(pixels), axis=0)
    locations, ray_index, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
    mesh_depth = np.full(len(pixels), np.inf)
    # Directions have unit camera-z, so the distance along the optical axis is |hit - origin| / |direction|.
    mesh_depth[ray_index] = np.linalg.norm(locations - origins[ray_index], axis=1) / np.linalg.norm(
        directions[ray_index], axis=1
    )
    rendered = depth.reshape(-1)[pixels].double().numpy()
    error = np.abs(mesh_depth - rendered)
    assert np.isfinite(mesh_depth).mean() > 0.99 and (rendered > 0).mean() > 0.99
    assert np.median(error) < 1e-4 and np.quantile(error[np.isfinite(error)], 0.99) < 1e-3


def test_reprojection_between_frames_agrees_with_gt_poses():
    scene = build_scene("room", seed=0)
    poses = torch.tensor(camera_path(scene, 40, seed=0), dtype=torch.float32)
    (_, depth_i), (_, depth_j) = (render_frame(scene, poses[k], CAMERA) for k in (5, 30))
    points = _backproject(depth_i, poses[5], CAMERA)[depth_i.reshape(-1) > 0]
    local = (points - poses[30][:3, 3]) @ poses[30][:3, :3]  # into camera j
    u = CAMERA.fx * local[:, 0] / local[:, 2] + CAMERA.cx
    v = CAMERA.fy * local[:, 1] / local[:, 2] + CAMERA.cy
    inside = (u >= 0) & (u <= CAMERA.width - 1) & (v >= 0) & (v <= CAMERA.height - 1) & (local[:, 2] > 0)
    # Inverse depth is linear in pixel coordinates on a plane, so bilinear sampling of it is exact there.
    grid = torch.stack([u[inside] / (CAMERA.width - 1), v[inside] / (CAMERA.height - 1)], -1) * 2 - 1
    inverse = torch.nn.functional.grid_sample((1 / depth_j)[None, None], grid[None, None], align_corners=True)
    error = (1 / inverse.reshape(-1) - local[inside, 2]).abs()
    assert inside.float().mean() > 0.3
    assert float(error.median()) < 1e-4  # sub-0.1 mm; the tail is occlusion and object edges
    identity = (depth_i.reshape(-1)[depth_i.reshape(-1) > 0] - depth_j.reshape(-1)[depth_i.reshape(-1) > 0]).abs()
    assert float(identity.median()) > 0.01  # the test can fail: without the poses the frames disagree


def test_cpp_and_torch_ray_casters_agree():
    scene = build_scene("apartment", seed=0)
    pose = torch.tensor(camera_path(scene, 300, seed=0)[250], dtype=torch.float32)
    a, _ = scene.cast_camera(pose, CAMERA, backend="torch")
    try:
        b, _ = scene.cast_camera(pose, CAMERA, backend="cpp")
    except RuntimeError as error:
        pytest.skip(str(error))
    assert torch.equal(a.index, b.index)
    # Different operation order: float32 rounding differs by well under 0.1 mm.
    assert torch.allclose(a.t, b.t, atol=1e-4) and torch.allclose(a.normal, b.normal, atol=1e-3)


@pytest.mark.parametrize("path", ["default", "loop"])
@pytest.mark.parametrize("name", ["room", "apartment"])
def test_trajectory_is_smooth_and_stays_clear_of_objects(name, path):
    scene = build_scene(name, seed=2)
    frames = lap_frames(scene) if path == "loop" else 400 if name == "room" else 650
    poses = camera_path(scene, frames, seed=2, path=path)
    positions = torch.tensor(poses[:, :3, 3], dtype=torch.float32)
    assert float(scene.sdf(positions).min()) > 0.25  # never inside (or touching) anything
    steps = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    cos = (np.einsum("nij,nij->n", poses[:-1, :3, :3], poses[1:, :3, :3]) - 1) / 2
    degrees = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    assert 0.01 < steps.mean() < 0.04 and steps.max() < 0.05
    assert 0.3 < degrees.mean() < 1.5 and degrees.max() < 3.0
    rotation = poses[:, :3, :3]
    assert np.allclose(np.einsum("nji,njk->nik", rotation, rotation), np.eye(3), atol=1e-9)


def test_apartment_path_leaves_a_4m_box_around_its_start():
    poses = camera_path(build_scene("apartment", seed=0), 650, seed=0)
    offset = np.abs(poses[:, :3, 3] - poses[0, :3, 3]).max(axis=0)
    assert offset.max() > 4.0


@pytest.mark.parametrize("name", ["room", "apartment"])
def test_loop_path_crosses_itself_and_comes_back_to_its_start(name):
    scene = build_scene(name, seed=1)
    frames = lap_frames(scene)
    poses = camera_path(scene, frames, seed=1, path="loop")
    xy, forward = poses[:, :2, 3], poses[:, :3, 2]
    assert np.linalg.norm(xy[-1] - xy[0]) < 0.1  # one step plus the hand's wobble
    assert np.degrees(np.arccos(forward[-1] @ forward[0])) < 30  # and it looks the same way again
    apart = np.abs(np.arange(frames)[:, None] - np.arange(frames)[None])
    apart = np.minimum(apart, frames - apart)  # frames apart along the closed lap
    close = np.linalg.norm(xy[:, None] - xy[None], axis=2) < 0.1
    assert bool((close & (apart > frames // 4)).any())  # it crosses its own path far from the start
    with pytest.raises(ValueError, match="unknown camera path 'spiral' for the room scene"):
        camera_path(build_scene("room"), 10, path="spiral")


def test_textures_have_gradients_at_several_scales():
    scene = build_scene("room", seed=0)
    pose = torch.tensor(camera_path(scene, 10)[0], dtype=torch.float32)
    rgb, _ = render_frame(scene, pose, DEFAULT_CAMERA.scaled(320, 240))
    grey = rgb.mean(-1)
    for factor in (1, 2, 4):
        small = torch.nn.functional.avg_pool2d(grey[None, None], factor)[0, 0]
        gradient = (small[:, 1:] - small[:, :-1]).abs().mean()
        assert gradient > 0.004 * factor, (factor, float(gradient))


def test_sensor_model_adds_noise_and_holes_that_can_be_switched_off():
    scene = build_scene("room", seed=0)
    pose = torch.tensor(camera_path(scene, 10)[3], dtype=torch.float32)
    rgb, exact = render_frame(scene, pose, CAMERA)
    noisy_rgb, noisy = render_frame(scene, pose, CAMERA, SensorModel(), torch.Generator().manual_seed(0))
    holes = noisy == 0
    assert float(holes.float().mean()) > 0 and bool((exact > 0).all())
    valid = ~holes
    error = (noisy - exact)[valid]
    assert 5e-4 < float(error.std()) < 2e-2 and abs(float(error.mean())) < 1e-3
    assert 0.002 < float((noisy_rgb - rgb).abs().mean()) < 0.02
    far = SensorModel(max_range=1.5)
    _, clipped = render_frame(scene, pose, CAMERA, far, torch.Generator().manual_seed(0))
    assert bool((clipped[exact > 1.6] == 0).all())


def test_unknown_scene_is_rejected():
    with pytest.raises(ValueError, match="unknown synthetic scene 'castle'"):
        build_scene("castle")
