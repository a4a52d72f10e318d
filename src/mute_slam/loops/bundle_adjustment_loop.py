"""Global bundle adjustment (paper, Bundle Adjustment): G keyframes drawn from the whole database."""

from __future__ import annotations

import torch

from mute_slam.hooks import PhaseResult
from mute_slam.loops.config import BundleAdjustmentConfig
from mute_slam.loops.joint_optimisation import JointOptimisationLoop
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.objective import Objective
from mute_slam.state import SLAMState


class BundleAdjustmentLoop(JointOptimisationLoop):
    """All trainable parameters and the sampled keyframes' poses; the oldest sampled keyframe is fixed.

    Refined keyframe poses go back into the trajectory, and every other frame keeps its pose relative to
    the keyframe before it, so the correction reaches the whole reported trajectory.

    Args:
        config: BA's budgets and cadence.
        lr_pose: learning rate of the keyframe poses (mapping's ``lr_pose``).
        n_stratified: free-space samples per ray (mapping's ``n_stratified``).
        optimise_poses: refine the keyframe poses (off: the map only).
    """

    def __init__(self, config: BundleAdjustmentConfig, lr_pose: float, n_stratified: int | None = None,
                 optimise_poses: bool = True) -> None:
        super().__init__()
        self.config, self.keyframe_lr_pose, self.keyframe_n_stratified = config, lr_pose, n_stratified
        self.optimise_keyframe_poses = optimise_poses

    def due(self, frame_index: int, keyframes: int) -> bool:
        c = self.config
        return c.enabled and frame_index > 0 and frame_index % c.every == 0 and keyframes >= c.min_keyframes

    def setup(self, state: SLAMState, objective: Objective, optimiser: MapOptimiser) -> None:
        keyframes = list(state.keyframes)
        pick = torch.randperm(len(keyframes), generator=state.generator)[: self.config.keyframes].tolist()
        window = sorted((keyframes[i] for i in pick), key=lambda k: k.index)
        self.before = {k.index: state.trajectory.pose(k.index).clone() for k in keyframes}
        self.configure(state, objective, optimiser, window, self.config.iters, self.config.rays,
                       optimise_poses=self.optimise_keyframe_poses,
                       lr_pose=self.keyframe_lr_pose, n_stratified=self.keyframe_n_stratified)

    def on_run_end(self) -> PhaseResult:
        result = super().on_run_end()
        if self.optimise_keyframe_poses:
            self.state.trajectory.propagate_keyframe_corrections(self.before, self.state.keyframes.indices)
        return result
