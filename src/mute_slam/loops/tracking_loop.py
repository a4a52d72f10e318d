"""Tracking (paper, Tracking): optimise one frame's pose with the map and decoders frozen."""

from __future__ import annotations

import torch

from mute_slam.geometry import params_to_pose, pixel_rays, pose_to_params
from mute_slam.hooks import TrackingResult
from mute_slam.keyframes import valid_pixels
from mute_slam.loops.base import Loop
from mute_slam.loops.config import TrackingConfig
from mute_slam.loops.observed_space import ObservedSpace
from mute_slam.map.scene import Scene
from mute_slam.objective import Objective
from mute_slam.runtime import make_adam
from mute_slam.structures import Frame


class TrackingLoop(Loop):
    """N_cam pixels away from the border are sampled once per frame; each advance renders them from the
    current pose (quaternion + translation) and takes an Adam step on the tracking objective. The pose
    with the lowest loss seen is kept.

    Reads the scene (frozen: no map gradients), the frame and the observed space if given; draws from
    ``generator``; writes nothing: the result's pose is for the caller to record.
    """

    def __init__(self, config: TrackingConfig) -> None:
        super().__init__()
        self.config = config

    def setup(self, scene: Scene, objective: Objective, frame: Frame, initial_pose: torch.Tensor,
              generator: torch.Generator, no_velocity: bool = False, observed: ObservedSpace | None = None) -> None:
        """``no_velocity``: the guess is the previous pose, a whole frame's motion away, so run the
        longer, faster ``first_iters`` schedule. ``observed``: rays come from the pixels that look into it."""
        self.scene, self.objective, self.frame, self.initial_pose = scene, objective, frame, initial_pose
        self.generator, self.observed = generator, observed
        c = self.config
        self.iters = c.first_iters if no_velocity else c.iters
        factor = c.first_lr_factor if no_velocity else 1.0
        self.lr_rotation, self.lr_translation = c.lr_rotation * factor, c.lr_translation * factor

    @property
    def done(self) -> bool:
        return self.iteration >= self.iters or self.converged

    def run(self) -> TrackingResult:
        with self.scene.frozen():
            return super().run()

    def reset(self) -> None:
        super().reset()
        q, t = pose_to_params(self.initial_pose)
        self.q, self.t = q.requires_grad_(), t.requires_grad_()
        self.optimizer = make_adam(
            [{"params": [self.q], "lr": self.lr_rotation}, {"params": [self.t], "lr": self.lr_translation}],
            betas=(0.5, 0.999),
        )
        pixels = valid_pixels(self.frame, self.config.border)
        if pixels.shape[0] == 0:
            pixels = valid_pixels(self.frame)
        if self.observed is not None:
            pixels = self.observed.select(pixels, self.frame.depth, self.frame.camera, self.initial_pose)
        self.best_loss, self.best_pose = float("inf"), self.initial_pose.clone()
        self.losses: list[float] = []
        self.watched: list[float] = []
        self.converged = False
        # The paper samples N_cam pixels once and optimises the pose on them; with the same rays (and
        # strata centres, no jitter) every iteration, losses are comparable and the best pose is meaningful.
        pick = torch.randint(0, pixels.shape[0], (self.config.rays,), generator=self.generator)
        self.uv = pixels[pick]

    def advance(self) -> None:
        frame, uv = self.frame, self.uv
        pose = params_to_pose(self.q, self.t)
        origins, directions = pixel_rays(uv, frame.camera, pose)
        rgb, depth = frame.rgb[uv[:, 1], uv[:, 0]], frame.depth[uv[:, 1], uv[:, 0]]
        with self.scene.deterministic_rendering(), self.scene.stratified_samples(self.config.n_stratified):
            loss = self.objective(self.scene, origins, directions, rgb, depth)
        if loss is None:
            return
        value = float(loss.detach())
        self.losses.append(value)
        self.watched.append(float(self.objective.last_watched))
        if value < self.best_loss:
            self.best_loss, self.best_pose = value, pose.detach().clone()
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        # Exponential decay from lr to lr * lr_decay over the run: large first steps catch up with the
        # motion the constant-velocity guess missed, small last steps settle (Adam's step is about lr).
        decay = self.config.lr_decay ** (self.iteration / max(1, self.iters - 1))
        for group, lr in zip(self.optimizer.param_groups, (self.lr_rotation, self.lr_translation)):
            group["lr"] = lr * decay
        if self.config.stop_below <= 0:
            self.optimizer.step()
            return
        before = torch.cat([self.q.detach(), self.t.detach()])
        self.optimizer.step()
        moved = float((torch.cat([self.q.detach(), self.t.detach()]) - before).abs().max())
        self.converged = moved < self.config.stop_below

    def on_run_end(self) -> TrackingResult:
        return TrackingResult(self.losses, self.iteration, self.seconds, self.best_pose, self.watched)
