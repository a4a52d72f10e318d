"""Mapping (paper, Mapping): the current frame and M co-visible keyframes, jointly with their poses."""

from __future__ import annotations

import torch

from mute_slam.geometry import backproject
from mute_slam.keyframes import Keyframe, valid_pixels
from mute_slam.loops.config import MappingConfig
from mute_slam.loops.joint_optimisation import FramePixels, JointOptimisationLoop
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.objective import Objective
from mute_slam.state import SLAMState
from mute_slam.structures import Frame


def covisible(frame: Frame, pose: torch.Tensor, keyframes: list[Keyframe], poses: list[torch.Tensor],
              generator: torch.Generator, samples: int = 200, margin: int = 20) -> list[Keyframe]:
    """Keyframes that see any of ``samples`` random surface points of ``frame`` (in front, inside the
    image by ``margin`` pixels), as the reference code's 'overlap' selection."""
    uv = valid_pixels(frame)
    if uv.shape[0] == 0 or not keyframes:
        return []
    uv = uv[torch.randint(0, uv.shape[0], (samples,), generator=generator)]
    points = backproject(uv, frame.depth[uv[:, 1], uv[:, 0]], frame.camera, pose)
    seen = []
    for keyframe, kf_pose in zip(keyframes, poses):
        cam = keyframe.camera
        u, v, z = cam.project((points - kf_pose[:3, 3]) @ kf_pose[:3, :3])
        inside = (z > 0) & (u >= margin) & (u < cam.width - margin) & (v >= margin) & (v < cam.height - margin)
        if bool(inside.any()):
            seen.append(keyframe)
    return seen


class MappingLoop(JointOptimisationLoop):
    """Window = up to M co-visible keyframes (the newest always among them) + the current frame."""

    def __init__(self, config: MappingConfig) -> None:
        super().__init__()
        self.config = config

    def setup(self, state: SLAMState, objective: Objective, optimiser: MapOptimiser, frame: Frame,
              first: bool, created: bool = False) -> None:
        """``first``: the first frame's initialisation (longer, faster, poses fixed); ``created``: the frame
        made a sub-map (``new_submap_iters``)."""
        keyframes = list(state.keyframes)
        poses = [state.trajectory.pose(k.index) for k in keyframes]
        candidates = covisible(frame, state.trajectory.pose(frame.index), keyframes, poses, state.generator)
        window: list = []
        if keyframes:
            newest = keyframes[-1]
            others = [k for k in candidates if k.index != newest.index]
            order = torch.randperm(len(others), generator=state.generator).tolist()
            window = sorted([others[i] for i in order[: self.config.window - 1]] + [newest], key=lambda k: k.index)
        window.append(FramePixels(frame))
        c = self.config
        iters, color_everywhere_iters = c.iters, 0
        if first:
            iters = c.first_iters
            color_everywhere_iters = iters if c.first_color_iters is None else c.first_color_iters
        elif created and c.new_submap_iters is not None:
            iters = c.new_submap_iters
        self.configure(
            state, objective, optimiser, window,
            iters=iters,
            rays=c.rays,
            optimise_poses=c.optimise_poses and not first,
            lr_pose=c.lr_pose,
            lr_factor=c.first_lr_factor if first else 1.0,
            last_share=c.current_frame_share,
            n_stratified=c.n_stratified,
            color_everywhere_iters=color_everywhere_iters,
            optimise_last=c.optimise_current,
        )
