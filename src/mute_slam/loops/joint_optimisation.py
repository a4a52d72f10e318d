"""Joint optimisation of the map, decoders and a window of frame poses: what mapping and global bundle
adjustment share (paper, Mapping and Bundle Adjustment)."""

from __future__ import annotations

import torch

from mute_slam.geometry import camera_directions, params_to_pose, pose_to_params, world_rays
from mute_slam.hooks import PhaseResult
from mute_slam.keyframes import Keyframe, valid_pixels
from mute_slam.loops.base import Loop
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.objective import Objective
from mute_slam.runtime import make_adam
from mute_slam.state import SLAMState
from mute_slam.structures import Frame


class FramePixels:
    """The current frame as a ray source with the same ``sample`` interface as a keyframe."""

    def __init__(self, frame: Frame) -> None:
        self.index, self.camera, self.frame = frame.index, frame.camera, frame
        self.uv = valid_pixels(frame)

    def sample(self, count: int, generator: torch.Generator | None = None):
        uv = self.uv[torch.randint(0, self.uv.shape[0], (count,), generator=generator)]
        return uv, self.frame.rgb[uv[:, 1], uv[:, 0]], self.frame.depth[uv[:, 1], uv[:, 0]]


class JointOptimisationLoop(Loop):
    """Each advance draws ``rays // len(window)`` rays from every window frame at its current pose,
    drops the rays its objective filters out (``mapping.ray_end``), and steps the map optimiser and the pose
    optimiser on the objective. The first window frame's pose stays fixed (it anchors the gauge).

    Reads the window's poses from the trajectory and draws from the state's generator; writes the scene
    (through the map optimiser) and, at the end of the run, the refined window poses into the trajectory.
    """

    def __init__(self) -> None:
        super().__init__()
        self.window: list[FramePixels | Keyframe] = []

    def configure(self, state: SLAMState, objective: Objective, optimiser: MapOptimiser,
                  window: list[FramePixels | Keyframe], iters: int, rays: int, optimise_poses: bool,
                  lr_pose: float, lr_factor: float = 1.0, last_share: float | None = None,
                  n_stratified: int | None = None, color_everywhere_iters: int = 0,
                  optimise_last: bool = True) -> None:
        """``last_share``: fraction of the rays drawn from the last window entry (the current frame);
        None splits the rays evenly. ``n_stratified``: free-space samples per ray (None: the renderer's).
        ``color_everywhere_iters``: the first this many iterations query colour at every sample whatever the
        renderer's ``color_min_weight``.
        ``optimise_last``: with ``optimise_poses``, the last window entry's pose is free too."""
        self.state, self.objective, self.optimiser = state, objective, optimiser
        self.window, self.iters, self.rays, self.last_share = window, iters, rays, last_share
        self.optimise_poses, self.lr_pose, self.lr_factor = optimise_poses, lr_pose, lr_factor
        self.n_stratified, self.color_everywhere_iters = n_stratified, color_everywhere_iters
        self.optimise_last = optimise_last

    @property
    def done(self) -> bool:
        return self.iteration >= self.iters

    def reset(self) -> None:
        super().reset()
        self.poses = torch.stack([self.state.trajectory.pose(source.index) for source in self.window])
        # The free poses are one (K, 4) quaternion and one (K, 3) translation leaf: Adam is element-wise, so this
        # steps them as one tensor per pose would, in a few ops where per-pose tensors cost a few hundred per
        # iteration in a window of 20 (and 40 in BA).
        last = len(self.window) - 1
        free = [k for k, source in enumerate(self.window)
                if self.optimise_poses and 0 < k and source.index != 0 and (k < last or self.optimise_last)]
        self.free = torch.tensor(free, dtype=torch.long, device=self.poses.device)
        self.pose_params = [p.requires_grad_() for p in pose_to_params(self.poses[self.free])] if len(self.free) else []
        self.pose_optimizer = make_adam(self.pose_params, lr=self.lr_pose) if self.pose_params else None
        self.optimiser.scale_lr(self.lr_factor)
        self.losses: list[float] = []

    def _window_poses(self) -> torch.Tensor:
        """(K, 4, 4) poses of the window, the free ones from their parameters (differentiable)."""
        if not self.pose_params:
            return self.poses
        return self.poses.index_put((self.free,), params_to_pose(*self.pose_params))

    def advance(self) -> None:
        counts = [max(1, self.rays // len(self.window))] * len(self.window)
        if self.last_share is not None and len(self.window) > 1:
            last = int(self.rays * self.last_share)
            counts = [max(1, (self.rays - last) // (len(self.window) - 1))] * (len(self.window) - 1) + [last]
        local, rgbs, depths = [], [], []
        for k, source in enumerate(self.window):
            uv, rgb, depth = source.sample(counts[k], self.state.generator)
            local.append(camera_directions(uv, source.camera)), rgbs.append(rgb), depths.append(depth)
        device = self.poses.device
        source_of_ray = torch.repeat_interleave(torch.arange(len(self.window), device=device),
                                                torch.tensor(counts, device=device))
        origins, directions = world_rays(torch.cat(local), self._window_poses()[source_of_ray])
        scene = self.state.scene
        everywhere = self.iteration < self.color_everywhere_iters
        with scene.stratified_samples(self.n_stratified), scene.color_everywhere(everywhere):
            loss = self.objective(scene, origins, directions, torch.cat(rgbs), torch.cat(depths))
        if loss is None:
            return
        self.losses.append(float(loss.detach()))
        self.optimiser.zero_grad()
        if self.pose_optimizer:
            self.pose_optimizer.zero_grad(set_to_none=True)
        self.optimiser.backward(loss)
        self.optimiser.step()
        if self.pose_optimizer:
            self.pose_optimizer.step()

    def on_run_end(self) -> PhaseResult:
        self.optimiser.scale_lr(1.0 / self.lr_factor)
        if self.pose_params:
            with torch.no_grad():
                poses = self._window_poses()
                for k in self.free.tolist():
                    self.state.trajectory.update(self.window[k].index, poses[k].clone())
        return PhaseResult(self.losses, self.iteration, self.seconds)
