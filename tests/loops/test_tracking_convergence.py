"""Tracking on an exact map: the default tracker keeps an exact guess (too large Adam rates kicked it
centimetres away on the synthetic room), halves a typical constant-velocity miss in its ten iterations, and
closes the first tracked frame's larger miss with its longer schedule."""

from __future__ import annotations

import sys

import pytest
import torch

from conftest import renderer_per_phase, use_field

from mute_slam.components import TSDFRenderer
from mute_slam.errors import DataError
from mute_slam.geometry import pixel_rays
from mute_slam.data import SyntheticDataset
from mute_slam.loops.config import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.loops.tracking_loop import TrackingLoop
from mute_slam.objective import Objective
from mute_slam.structures import Camera, Frame
from mute_slam.system import MuteSLAM, default_tracking_losses

TRUNCATION = 0.06
# A room corner: walls at z = 2 and x = 1, floor at y = 0.8 (OpenCV axes, y down); every translation shows.
PLANES = torch.tensor([[0.0, 0.0, -1.0, 2.0], [-1.0, 0.0, 0.0, 1.0], [0.0, -1.0, 0.0, 0.8]])


def corner_sdf(x: torch.Tensor) -> torch.Tensor:
    return (x @ PLANES[:, :3].T + PLANES[:, 3]).min(dim=1).values


def texture(x: torch.Tensor) -> torch.Tensor:
    wave = 0.5 + 0.25 * torch.sin(9.0 * x) + 0.2 * torch.sin(23.0 * x.roll(1, dims=1))
    return wave.clamp(0, 1)


def corner_field(x: torch.Tensor):
    return (corner_sdf(x) / TRUNCATION).clamp(-1, 1), texture(x)


def render_frame(pose: torch.Tensor) -> Frame:
    camera = Camera(width=80, height=60, fx=60.0, fy=60.0, cx=39.5, cy=29.5)
    v, u = torch.meshgrid(torch.arange(60), torch.arange(80), indexing="ij")
    uv = torch.stack([u.flatten(), v.flatten()], dim=1)
    origins, directions = pixel_rays(uv, camera, pose)
    # Ray-plane hits (the corner is convex from inside: the nearest positive hit is the surface).
    normals, offsets = PLANES[:, :3], PLANES[:, 3]
    t = -(origins @ normals.T + offsets) / (directions @ normals.T)
    t = torch.where(t > 0, t, torch.full_like(t, float("inf"))).min(dim=1).values
    z_axis = pose[:3, 2]
    depth = t * (directions @ z_axis)  # along the optical axis
    rgb = texture(origins + t[:, None] * directions)
    return Frame(index=1, rgb=rgb.reshape(60, 80, 3), depth=depth.reshape(60, 80), camera=camera, pose=pose)


def track(config: TrackingConfig, offset: torch.Tensor, no_velocity: bool = False) -> float:
    return track_result(config, offset, no_velocity)[0]


def track_result(config: TrackingConfig, offset: torch.Tensor, no_velocity: bool = False) -> tuple[float, int]:
    """(translation error in metres, iterations run)."""
    scene = MuteSLAM(renderer=TSDFRenderer(beta=25.0, learnable_beta=False)).scene
    use_field(scene, corner_field)
    scene.multimap.add_submap(torch.tensor([[-3.0, -3.0, -1.0], [1.5, 1.5, 3.0]]))
    truth = torch.eye(4)
    truth[:3, 3] = torch.tensor([0.1, -0.1, 0.3])
    guess = truth.clone()
    guess[:3, 3] += offset
    loop = TrackingLoop(config)
    objective = Objective(default_tracking_losses(), config.outlier_factor)
    loop.setup(scene, objective, render_frame(truth), guess, torch.Generator(), no_velocity=no_velocity)
    result = loop.run()
    return float((result.pose[:3, 3] - truth[:3, 3]).norm()), result.iterations


FULL = {"rays": 500, "stop_below": 0.0}  # every iteration of the schedule runs


def test_tracker_keeps_a_good_guess_and_closes_in_on_a_missed_one():
    assert track(TrackingConfig(**FULL), torch.zeros(3)) < 0.001
    offset = torch.tensor([0.004, -0.003, 0.003])  # 5.8 mm: a typical constant-velocity miss
    settled = track(TrackingConfig(**FULL), offset)
    assert settled < 0.5 * offset.norm(), settled
    # A tracker that does not move (no iterations) keeps the whole miss.
    assert abs(track(TrackingConfig(**FULL, iters=0), offset) - offset.norm()) < 1e-6


def test_first_tracked_frame_runs_long_enough_to_cover_a_whole_frame_of_motion():
    # Frame 1 starts from frame 0's pose (no velocity yet): about 2 cm off on the synthetic scenes.
    offset = torch.tensor([0.012, -0.010, 0.012])
    plain = track(TrackingConfig(**FULL), offset)
    first = track(TrackingConfig(**FULL), offset, no_velocity=True)
    assert plain > 0.4 * offset.norm(), plain  # ten small steps stop half way (measured 10.5 mm of 19.7)
    assert first < 0.2 * offset.norm(), first  # measured 2.2 mm


def test_default_early_stop_trades_a_little_convergence_for_fewer_iterations():
    # The default stops once an Adam step moves the pose by < 0.3 mm: on the analytic corner after 4 of 10
    # iterations, 2.9 mm from the truth where the full schedule ends 2.1 mm off (on the synthetic room, TUM and
    # 7-Scenes the sequences' ATE was equal or better with it; see the README's speed table).
    offset = torch.tensor([0.004, -0.003, 0.003])
    full_error, full_iterations = track_result(TrackingConfig(**FULL), offset)
    error, iterations = track_result(TrackingConfig(rays=500), offset)
    assert full_iterations == 10 and iterations < 10
    assert error < 0.6 * offset.norm() and error < full_error + 1e-3, (error, full_error)
    exact_error, exact_iterations = track_result(TrackingConfig(rays=500), torch.zeros(3))
    assert exact_error < 0.001 and exact_iterations < 10
    # A threshold no step reaches stops nothing.
    assert track_result(TrackingConfig(rays=500, stop_below=1e-9), offset)[1] == 10


def test_fewer_free_space_samples_in_tracking_close_the_same_miss(monkeypatch):
    # tracking.n_stratified renders the tracker's rays with fewer free-space samples (the pose gradient comes
    # from the samples near the surface); the renderer keeps its own count for mapping.
    offset = torch.tensor([0.004, -0.003, 0.003])
    full = track(TrackingConfig(**FULL), offset)
    scene_sizes = []

    def counting_field(x, field=corner_field):
        scene_sizes.append(x.shape[0])
        return field(x)

    monkeypatch.setattr(sys.modules[__name__], "corner_field", counting_field)
    few = track(TrackingConfig(**FULL, n_stratified=8), offset)
    assert scene_sizes and all(n % (8 + 8) == 0 and n <= 500 * (8 + 8) for n in scene_sizes)  # 500 rays, 8 + 8
    assert few < 0.6 * offset.norm() and abs(few - full) < 1e-3, (few, full)


def test_tracking_sample_count_is_restored_and_checked_at_start_up():
    scene = MuteSLAM(renderer=TSDFRenderer()).scene
    with scene.stratified_samples(8):
        assert scene.renderer.n_stratified == 8
    assert scene.renderer.n_stratified == 32
    with pytest.raises(DataError, match="tracking.n_stratified must be >= 1"):
        MuteSLAM(tracking=TrackingConfig(n_stratified=0))
    with pytest.raises(DataError, match="mapping.n_stratified must be >= 1"):
        MuteSLAM(mapping=MappingConfig(n_stratified=0))


def test_each_phase_renders_its_own_free_space_sample_count(tmp_path):
    data = SyntheticDataset("room", 3, 48, 36, root=tmp_path)
    model = MuteSLAM(renderer=TSDFRenderer(), tracking=TrackingConfig(iters=2, rays=100, n_stratified=8),
                     mapping=MappingConfig(every=1, first_iters=2, iters=2, rays=200, n_stratified=12),
                     bundle_adjustment=BundleAdjustmentConfig(every=2, min_keyframes=1, iters=1, rays=200))
    seen = renderer_per_phase(model, [data[i] for i in range(3)], lambda renderer: renderer.n_stratified)
    counts = {name: {n for p, _, n in seen if p == name} for name in ("tracking", "mapping", "bundle adjustment")}
    assert counts == {"tracking": {8}, "mapping": {12}, "bundle adjustment": {12}}
    assert model.scene.renderer.n_stratified == 32
