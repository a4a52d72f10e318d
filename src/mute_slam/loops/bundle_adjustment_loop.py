"""Global bundle adjustment (paper, Bundle Adjustment): G keyframes drawn from the whole database."""

from __future__ import annotations

import torch

from mute_slam.loops.config import BundleAdjustmentConfig
from mute_slam.loops.joint_optimisation import JointOptimisationLoop


class BundleAdjustmentLoop(JointOptimisationLoop):
    """All trainable parameters and the sampled keyframes' poses; the oldest sampled keyframe is fixed.

    Refined keyframe poses go back into the trajectory, and every other frame keeps its pose relative to
    the keyframe before it, so the correction reaches the whole reported trajectory.
    """

    def __init__(self, config: BundleAdjustmentConfig) -> None:
        super().__init__()
        self.config = config

    def due(self, frame_index: int, keyframes: int) -> bool:
        c = self.config
        return c.enabled and frame_index > 0 and frame_index % c.every == 0 and keyframes >= c.min_keyframes

    def setup(self, system) -> None:
        keyframes = list(system.keyframes)
        pick = torch.randperm(len(keyframes), generator=system.generator)[: self.config.keyframes].tolist()
        window = sorted((keyframes[i] for i in pick), key=lambda k: k.index)
        self.before = {k.index: system.trajectory.pose(k.index).clone() for k in keyframes}
        self.configure(system, window, self.config.iters, self.config.rays, optimise_poses=True,
                       lr_pose=system.mapping_config.lr_pose)

    def on_run_end(self) -> None:
        super().on_run_end()
        self.system.trajectory.propagate_keyframe_corrections(self.before, self.system.keyframes.indices)
