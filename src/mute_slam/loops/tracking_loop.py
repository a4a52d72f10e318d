"""Tracking (paper, Tracking): optimise one frame's pose with the map and decoders frozen."""

from __future__ import annotations

import torch

from mute_slam.geometry import params_to_pose, pixel_rays, pose_to_params
from mute_slam.keyframes import valid_pixels
from mute_slam.loops.base import Loop
from mute_slam.loops.config import TrackingConfig
from mute_slam.runtime import make_adam


class TrackingLoop(Loop):
    """N_cam pixels away from the border are sampled once per frame; each advance renders them from the
    current pose (quaternion + translation) and takes an Adam step on the four tracking losses. The pose
    with the lowest loss seen is kept."""

    def __init__(self, config: TrackingConfig) -> None:
        super().__init__()
        self.config = config
        self.system = self.frame = self.initial_pose = None
        self.last_loss = float("nan")

    def setup(self, system, frame, initial_pose: torch.Tensor, no_velocity: bool = False) -> None:
        """``no_velocity``: the guess is the previous pose, a whole frame's motion away, so run the
        longer, faster ``first_iters`` schedule."""
        self.system, self.frame, self.initial_pose = system, frame, initial_pose
        c = self.config
        self.iters = c.first_iters if no_velocity else c.iters
        factor = c.first_lr_factor if no_velocity else 1.0
        self.lr_rotation, self.lr_translation = c.lr_rotation * factor, c.lr_translation * factor

    @property
    def done(self) -> bool:
        return self.iteration >= self.iters

    def reset(self) -> None:
        super().reset()
        q, t = pose_to_params(self.initial_pose)
        self.q, self.t = q.requires_grad_(), t.requires_grad_()
        self.optimizer = make_adam(
            [{"params": [self.q], "lr": self.lr_rotation}, {"params": [self.t], "lr": self.lr_translation}],
            betas=(0.5, 0.999),
        )
        self.pixels = valid_pixels(self.frame, self.config.border)
        if self.pixels.shape[0] == 0:
            self.pixels = valid_pixels(self.frame)
        self.best_loss, self.best_pose = float("inf"), self.initial_pose.clone()
        self.losses: list[float] = []
        # The paper samples N_cam pixels once and optimises the pose on them; with the same rays (and
        # strata centres, no jitter) every iteration, losses are comparable and the best pose is meaningful.
        pick = torch.randint(0, self.pixels.shape[0], (self.config.rays,), generator=self.system.generator)
        self.uv = self.pixels[pick]

    def advance(self) -> None:
        system, frame, uv = self.system, self.frame, self.uv
        pose = params_to_pose(self.q, self.t)
        origins, directions = pixel_rays(uv, frame.camera, pose)
        rgb, depth = frame.rgb[uv[:, 1], uv[:, 0]], frame.depth[uv[:, 1], uv[:, 0]]
        with system.deterministic_rendering():
            loss = system.objective(system.tracking_losses, origins, directions, rgb, depth,
                                    self.config.outlier_factor)
        if loss is None:
            return
        value = float(loss.detach())
        self.losses.append(value)
        if value < self.best_loss:
            self.best_loss, self.best_pose = value, pose.detach().clone()
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        # Exponential decay from lr to lr * lr_decay over the run: large first steps catch up with the
        # motion the constant-velocity guess missed, small last steps settle (Adam's step is about lr).
        decay = self.config.lr_decay ** (self.iteration / max(1, self.iters - 1))
        for group, lr in zip(self.optimizer.param_groups, (self.lr_rotation, self.lr_translation)):
            group["lr"] = lr * decay
        self.optimizer.step()

    def on_run_end(self) -> torch.Tensor:
        self.last_loss = self.best_loss
        return self.best_pose
