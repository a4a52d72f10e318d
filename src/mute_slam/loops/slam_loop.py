"""The SLAM loop: what happens to every frame, in a fixed, documented order."""

from __future__ import annotations

import torch

from mute_slam.geometry import constant_velocity
from mute_slam.loops.bundle_adjustment_loop import BundleAdjustmentLoop
from mute_slam.loops.config import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.loops.mapping_loop import MappingLoop
from mute_slam.loops.tracking_loop import TrackingLoop
from mute_slam.structures import Frame


class SLAMLoop:
    """Runs one frame through the phases of MUTE-SLAM::

        for frame in sequence:                       # one Lightning batch
            pose = initial pose                       # GT/identity at frame 0, else constant velocity
            tracking:  for it in iters: render N_cam rays, step the pose     (skipped at frame 0)
            allocation (state change): add a sub-map if > P of the points are outside all sub-maps
            mapping:   if frame 0, every K frames, or a sub-map was created:
                           for it in iters: rays of frame + M co-visible keyframes, step map + poses
            keyframing (state change): every K-th frame and sub-map-creating frames join the database
            bundle adjustment: every 20 frames once enough keyframes exist:
                           for it in iters: rays of G global keyframes, step map + keyframe poses

    Phase hooks ``on_<phase>_start/_end`` fire around each phase; the two state-changing steps are the
    always-on :class:`SubmapAllocation` and :class:`Keyframing` callbacks, called here at these points.
    """

    def __init__(self, tracking: TrackingConfig, mapping: MappingConfig, ba: BundleAdjustmentConfig) -> None:
        self.tracking = TrackingLoop(tracking)
        self.mapping = MappingLoop(mapping)
        self.bundle_adjustment = BundleAdjustmentLoop(ba)
        self.frames_done = 0

    def initial_pose(self, system, frame: Frame) -> torch.Tensor:
        previous = system.trajectory.last(2)
        if not previous:
            return frame.pose.clone() if frame.pose is not None else torch.eye(4)
        if len(previous) == 1 or not self.tracking.config.constant_velocity:
            return previous[-1].clone()
        return constant_velocity(previous[1], previous[0])

    def step(self, system, frame: Frame) -> None:
        first = len(system.trajectory) == 0
        pose = self.initial_pose(system, frame)
        if not first:
            system.dispatch("on_tracking_start", frame)
            self.tracking.setup(system, frame, pose, no_velocity=len(system.trajectory) == 1)
            with system.frozen_map():
                pose = self.tracking.run()
        system.trajectory.record(frame, pose)
        if not first:
            system.dispatch("on_tracking_end", frame)

        created = system.allocation.allocate(system.trainer_or_none, system, frame)

        if first or created or frame.index % self.mapping.config.every == 0:
            system.dispatch("on_mapping_start", frame)
            self.mapping.setup(system, frame, first)
            self.mapping.run()
            system.dispatch("on_mapping_end", frame)

        system.keyframing.update(system.trainer_or_none, system, frame, created or first)

        if self.bundle_adjustment.due(frame.index, len(system.keyframes)):
            system.dispatch("on_bundle_adjustment_start", frame)
            self.bundle_adjustment.setup(system)
            self.bundle_adjustment.run()
            system.dispatch("on_bundle_adjustment_end", frame)
        self.frames_done += 1

    def state_dict(self) -> dict:
        return {
            "frames_done": self.frames_done,
            "tracking": self.tracking.state_dict(),
            "mapping": self.mapping.state_dict(),
            "bundle_adjustment": self.bundle_adjustment.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.frames_done = state["frames_done"]
        self.tracking.load_state_dict(state["tracking"])
        self.mapping.load_state_dict(state["mapping"])
        self.bundle_adjustment.load_state_dict(state["bundle_adjustment"])
