"""Mapping and BA step every free window pose as one batch: the same as one parameter pair per pose."""

from __future__ import annotations

import torch

from mute_slam.data import SyntheticDataModule
from mute_slam.geometry import params_to_pose, pixel_rays, pose_to_params
from mute_slam.keyframing import Keyframing
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.loops.joint_optimisation import FramePixels, JointOptimisationLoop
from mute_slam.loops.mapping_loop import MappingLoop
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.runtime import make_adam
from mute_slam.system import MuteSLAM


class PerPoseLoop(JointOptimisationLoop):
    """The second implementation: a quaternion and a translation tensor per free pose, rays per window entry."""

    def reset(self) -> None:
        super().reset()
        poses = [self.state.trajectory.pose(source.index) for source in self.window]
        fixed = [k == 0 or not self.optimise_poses or source.index == 0 for k, source in enumerate(self.window)]
        self.per_pose = [None if f else [p.requires_grad_() for p in pose_to_params(pose)]
                         for pose, f in zip(poses, fixed)]
        self.plain = poses
        free = [p for pair in self.per_pose if pair for p in pair]
        self.pose_optimizer = make_adam(free, lr=self.lr_pose)
        self.pose_params = free  # on_run_end writes back through _window_poses

    def _window_poses(self) -> torch.Tensor:
        return torch.stack([pose if pair is None else params_to_pose(*pair)
                            for pose, pair in zip(self.plain, self.per_pose)])

    def advance(self) -> None:
        rays = [source.sample(self.rays // len(self.window), self.state.generator) for source in self.window]
        origins, directions = zip(*(pixel_rays(uv, source.camera, pose)
                                    for (uv, _, _), source, pose in zip(rays, self.window, self._window_poses())))
        loss = self.objective(self.state.scene, torch.cat(origins), torch.cat(directions),
                              torch.cat([r[1] for r in rays]), torch.cat([r[2] for r in rays]))
        self.losses.append(float(loss.detach()))
        self.optimiser.zero_grad()
        self.pose_optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimiser.step()
        self.pose_optimizer.step()


def _mapped_system() -> MuteSLAM:
    torch.manual_seed(0)
    system = MuteSLAM(
        tracking=TrackingConfig(iters=3, first_iters=5, rays=128),
        mapping=MappingConfig(every=2, iters=3, rays=256, first_iters=20),
        bundle_adjustment=BundleAdjustmentConfig(enabled=False),
        submaps=SubmapAllocation(threshold=0.99, expand=2.0),
        keyframes=Keyframing(every=1, pixels=512),
    )
    data = SyntheticDataModule(frames=6, width=64, height=48, noise=False)
    data.setup("fit")
    for frame in data.train_dataloader():
        system.step(frame)
    return system


def _run(loop: JointOptimisationLoop):
    """Four iterations of ``loop`` over all keyframes of a freshly mapped system: losses, poses before and after,
    the first sub-map's TSDF table."""
    system = _mapped_system()
    torch.manual_seed(1)  # the renderer's jitter
    system.state.generator.manual_seed(2)  # the rays
    window = list(system.state.keyframes)
    loop.configure(system.state, system.mapping_objective, system.map_optimiser, window, iters=4, rays=300,
                   optimise_poses=True, lr_pose=1e-3)
    before = [system.state.trajectory.pose(k.index).clone() for k in window]
    result = loop.run()
    after = [system.state.trajectory.pose(k.index).clone() for k in window]
    return result.losses, before, after, system.scene.multimap.submaps[0].tsdf_encoder.table.detach()


def test_batched_window_poses_step_as_one_pair_per_pose():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # two systems built alike are alike
    try:
        results = [_run(loop) for loop in (JointOptimisationLoop(), PerPoseLoop())]
    finally:
        torch.set_num_threads(threads)
    (losses, before, after, table), (ref_losses, _, ref_after, ref_table) = results
    assert len(before) == 6 and len(losses) == 4
    torch.testing.assert_close(torch.tensor(losses), torch.tensor(ref_losses), rtol=1e-5, atol=0)
    torch.testing.assert_close(torch.stack(after), torch.stack(ref_after), rtol=0, atol=1e-6)
    # Adam turns rounding in a near-zero table gradient into up to a step of lr: a few rows, less than a step.
    differ = (table - ref_table).abs()
    assert float((differ > 1e-6).float().mean()) < 1e-3 and float(differ.max()) < MappingConfig().lr_tables
    assert torch.equal(after[0], before[0])  # the first window pose anchors the gauge
    moved = [float((a - b).abs().max()) for a, b in zip(after[1:], before[1:])]
    assert min(moved) > 1e-5, moved  # every free pose was stepped and written back


def test_the_current_frame_can_keep_its_tracked_pose():
    system = _mapped_system()
    window = list(system.state.keyframes)
    loop = JointOptimisationLoop()
    loop.configure(system.state, system.mapping_objective, system.map_optimiser, window, iters=3, rays=300,
                   optimise_poses=True, lr_pose=1e-3, optimise_last=False)
    before = [system.state.trajectory.pose(k.index).clone() for k in window]
    loop.run()
    after = [system.state.trajectory.pose(k.index).clone() for k in window]
    assert torch.equal(after[-1], before[-1]) and torch.equal(after[0], before[0])
    assert min(float((a - b).abs().max()) for a, b in zip(after[1:-1], before[1:-1])) > 1e-5
    # Mapping hands its config's switch to the loop: the current frame is the last window entry.
    data = SyntheticDataModule(frames=6, width=64, height=48, noise=False)
    free = {}
    for optimise_current in (True, False):
        mapping = MappingLoop(MappingConfig(optimise_current=optimise_current))
        mapping.setup(system.state, system.mapping_objective, system.map_optimiser, data.dataset[5], first=False)
        mapping.reset()
        assert isinstance(mapping.window[-1], FramePixels) and mapping.window[-1].index == 5
        free[optimise_current] = mapping.free.tolist()
    last = len(mapping.window) - 1
    assert last in free[True] and free[False] == [k for k in free[True] if k != last]
