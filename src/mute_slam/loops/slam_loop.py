"""The SLAM loop: what happens to every frame, in a fixed, documented order."""

from __future__ import annotations

import time

import torch

from mute_slam.geometry import constant_velocity
from mute_slam.hooks import SLAMHooks
from mute_slam.keyframing import Keyframing
from mute_slam.loops.bundle_adjustment_loop import BundleAdjustmentLoop
from mute_slam.loops.config import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.loops.mapping_loop import MappingLoop
from mute_slam.loops.tracking_loop import TrackingLoop
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.objective import Objective
from mute_slam.state import SLAMState
from mute_slam.structures import Frame


class SLAMLoop:
    """Runs one frame through the phases of MUTE-SLAM::

        for frame in sequence:                       # one Lightning batch
            pose = initial pose                       # GT/identity at frame 0, else constant velocity
            tracking:  for it in iters: render N_cam rays, step the pose     (skipped at frame 0)
            allocation (policy): add a sub-map if > P of the points are outside all sub-maps
            mapping:   if frame 0, every K frames, or a sub-map was created:
                           for it in iters: rays of frame + M co-visible keyframes, step map + poses
            keyframing (policy): every K-th frame and sub-map-creating frames join the database
            bundle adjustment: every 20 frames once enough keyframes exist:
                           for it in iters: rays of G global keyframes, step map + keyframe poses

    Phase hooks ``on_<phase>_start/_end`` fire around each phase (the end hook with what the phase
    produced); ``on_submap_added`` and ``on_keyframe_added`` fire when the loop has created one.

    Args:
        tracking, mapping, bundle_adjustment: the phases' hyper-parameters.
        tracking_objective: what tracking minimises (with its outlier rule).
        mapping_objective: what mapping and BA minimise.
        allocation: when a sub-map is due and its box.
        keyframing: which frames become keyframes.
    """

    def __init__(self, tracking: TrackingConfig, mapping: MappingConfig, bundle_adjustment: BundleAdjustmentConfig,
                 tracking_objective: Objective, mapping_objective: Objective, allocation: SubmapAllocation,
                 keyframing: Keyframing) -> None:
        self.tracking = TrackingLoop(tracking)
        self.mapping = MappingLoop(mapping)
        self.bundle_adjustment = BundleAdjustmentLoop(bundle_adjustment, lr_pose=mapping.lr_pose)
        self.tracking_objective, self.mapping_objective = tracking_objective, mapping_objective
        self.allocation, self.keyframing = allocation, keyframing
        self.frames_done = 0
        self.frame_seconds: list[float] = []

    def initial_pose(self, state: SLAMState, frame: Frame) -> torch.Tensor:
        previous = state.trajectory.last(2)
        if not previous:
            return frame.pose.clone() if frame.pose is not None else torch.eye(4)
        if len(previous) == 1 or not self.tracking.config.constant_velocity:
            return previous[-1].clone()
        return constant_velocity(previous[1], previous[0])

    def step(self, state: SLAMState, optimiser: MapOptimiser, frame: Frame, hooks: SLAMHooks | None = None) -> None:
        """Process ``frame``: reads and writes ``state``, steps ``optimiser``, tells ``hooks``."""
        start = time.perf_counter()
        hooks = hooks or SLAMHooks()
        first = len(state.trajectory) == 0
        pose = self.initial_pose(state, frame)
        if not first:
            hooks.on_tracking_start(frame)
            self.tracking.setup(state.scene, self.tracking_objective, frame, pose, state.generator,
                                no_velocity=len(state.trajectory) == 1)
            tracked = self.tracking.run()
            pose = tracked.pose
        state.trajectory.record(frame, pose)
        if not first:
            hooks.on_tracking_end(frame, tracked)

        bound = self.allocation.new_bound(state.scene.multimap, frame, pose, state.generator)
        if bound is not None:
            state.scene.multimap.add_submap(bound)
            optimiser.add_submap(len(state.scene.multimap) - 1)
            hooks.on_submap_added(len(state.scene.multimap) - 1)
        created = bound is not None

        if first or created or frame.index % self.mapping.config.every == 0:
            hooks.on_mapping_start(frame)
            self.mapping.setup(state, self.mapping_objective, optimiser, frame, first)
            hooks.on_mapping_end(frame, self.mapping.run())

        if self.keyframing.due(frame.index, created or first, state.keyframes):
            state.keyframes.add(frame, self.keyframing.pixels, state.generator)
            hooks.on_keyframe_added(frame.index)

        if self.bundle_adjustment.due(frame.index, len(state.keyframes)):
            hooks.on_bundle_adjustment_start(frame)
            self.bundle_adjustment.setup(state, self.mapping_objective, optimiser)
            hooks.on_bundle_adjustment_end(frame, self.bundle_adjustment.run())
        self.frames_done += 1
        self.frame_seconds.append(time.perf_counter() - start)

    def state_dict(self) -> dict:
        return {
            "frames_done": self.frames_done,
            "frame_seconds": list(self.frame_seconds),
            "tracking": self.tracking.state_dict(),
            "mapping": self.mapping.state_dict(),
            "bundle_adjustment": self.bundle_adjustment.state_dict(),
            "allocation": self.allocation.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.frames_done = state["frames_done"]
        self.frame_seconds = list(state["frame_seconds"])
        self.tracking.load_state_dict(state["tracking"])
        self.mapping.load_state_dict(state["mapping"])
        self.bundle_adjustment.load_state_dict(state["bundle_adjustment"])
        self.allocation.load_state_dict(state["allocation"])
