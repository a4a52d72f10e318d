"""The SLAM loop: what happens to every frame, in a fixed, documented order."""

from __future__ import annotations

import dataclasses
import time
import warnings

import torch

from mute_slam.errors import DataError, DataWarning
from mute_slam.geometry import constant_velocity
from mute_slam.hooks import LoopClosureResult, SLAMHooks, TrackingResult
from mute_slam.keyframing import Keyframing
from mute_slam.loops.bundle_adjustment_loop import BundleAdjustmentLoop
from mute_slam.loops.config import (BundleAdjustmentConfig, ConcurrencyConfig, LoopClosureConfig, MappingConfig,
                                    RelocalisationConfig, TrackingConfig)
from mute_slam.loops.loop_closure import LoopCloser
from mute_slam.loops.mapping_loop import MappingLoop
from mute_slam.loops.mapping_worker import MappingWorker
from mute_slam.loops.odometry import DepthOdometry
from mute_slam.loops.observed_space import ObservedSpace
from mute_slam.loops.relocalisation import Relocaliser
from mute_slam.loops.tracking_loop import TrackingLoop
from mute_slam.loops.tracking_watch import TrackingWatch
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.map.scene import Scene
from mute_slam.objective import Objective
from mute_slam.state import SLAMState
from mute_slam.structures import Frame

# Below this fraction of pixels with depth, a frame is not tracked or mapped (tracking samples its rays there).
MIN_DEPTH_FRACTION = 0.001


class SLAMLoop:
    """Runs one frame through the phases of MUTE-SLAM::

        for frame in sequence:                       # one Lightning batch
            pose = initial pose                       # GT/identity at frame 0, else constant velocity
                                                      # (odometry on: refined by ICP of the last keyframe)
            tracking:  for it in iters: render N_cam rays, step the pose     (skipped at frame 0)
                       (observed_voxel set: the rays only from pixels into space a keyframe observed)
                       lost (loss >> recent median): track again from the poses of registered keyframes
            allocation (policy): add a sub-map if > P of the points are outside all sub-maps
            mapping:   if frame 0, every K frames, or a sub-map was created:
                           for it in iters: rays of frame + M co-visible keyframes, step map + poses
            keyframing (policy): every K-th frame and sub-map-creating frames join the database
                       loop closure: a verified loop to an old keyframe that disagrees with the estimate
                           corrects poses (pose graph) and sub-maps (rigidly), then a short map-only BA
            bundle adjustment: every 20 frames once enough keyframes exist:
                           for it in iters: rays of G global keyframes, step map + keyframe poses

    Phase hooks ``on_<phase>_start/_end`` fire around each phase (the end hook with what the phase
    produced); ``on_submap_added`` and ``on_keyframe_added`` fire when the loop has created one,
    ``on_loop_closed`` after a closure. With concurrency on, the map side (allocation to BA) runs on a worker
    thread, its hooks fire there, in the same order per frame; tracking waits when the worker is ``max_lag``
    frames behind; a loop found there is closed on the tracking thread before the next frame, once the
    worker has caught up (nothing else moves the poses then).

    Args:
        tracking, mapping, bundle_adjustment: the phases' hyper-parameters.
        tracking_objective: what tracking minimises (with its outlier rule).
        mapping_objective: what mapping and BA minimise.
        allocation: when a sub-map is due and its box.
        keyframing: which frames become keyframes.
        concurrency: tracking beside mapping (off: the phases run in order).
        relocalisation: place recognition on keyframes for frames tracking lost (off: keep the lost pose).
        loop_closure: loops between keyframes far apart in time, closed by a pose graph (off: none).
    """

    def __init__(self, tracking: TrackingConfig, mapping: MappingConfig, bundle_adjustment: BundleAdjustmentConfig,
                 tracking_objective: Objective, mapping_objective: Objective, allocation: SubmapAllocation,
                 keyframing: Keyframing, concurrency: ConcurrencyConfig | None = None,
                 relocalisation: RelocalisationConfig | None = None,
                 loop_closure: LoopClosureConfig | None = None) -> None:
        self.tracking = TrackingLoop(tracking)
        self.tracking_watch = TrackingWatch(tracking.lost_factor)
        self.odometry = DepthOdometry(tracking.odometry_colour) if tracking.odometry else None
        self.observed = ObservedSpace(tracking.observed_voxel) if tracking.observed_voxel else None
        loop_closure = loop_closure or LoopClosureConfig()
        if tracking.ground_truth_poses:
            loop_closure = dataclasses.replace(loop_closure, enabled=False)  # the poses are right already
        self.loop_closer = LoopCloser(loop_closure)
        self.relocaliser = Relocaliser(relocalisation or RelocalisationConfig(), keep_places=loop_closure.enabled)
        self.pending_loop: tuple | None = None  # (state, optimiser, frame, edge, hooks) of a loop to close
        self.motion_reset = False  # the last pose came from relocalisation: no velocity to extrapolate
        if tracking.ground_truth_poses:
            mapping = dataclasses.replace(mapping, optimise_poses=False)
        self.mapping = MappingLoop(mapping)
        self.bundle_adjustment = BundleAdjustmentLoop(bundle_adjustment, lr_pose=mapping.lr_pose,
                                                     n_stratified=mapping.n_stratified,
                                                     optimise_poses=not tracking.ground_truth_poses)
        # After a loop closure: the map, not the poses, follows the corrected poses for a few iterations.
        self.settle = BundleAdjustmentLoop(dataclasses.replace(bundle_adjustment, iters=loop_closure.settle_iters),
                                           lr_pose=mapping.lr_pose, n_stratified=mapping.n_stratified,
                                           optimise_poses=False)
        self.tracking_objective, self.mapping_objective = tracking_objective, mapping_objective
        self.allocation, self.keyframing = allocation, keyframing
        self.concurrency = concurrency or ConcurrencyConfig()
        self.worker: MappingWorker | None = None
        self.frames_done = 0
        self.frame_seconds: list[float] = []

    def initial_pose(self, state: SLAMState, frame: Frame) -> torch.Tensor:
        previous = state.trajectory.last(2)
        if not previous:
            return frame.pose.clone() if frame.pose is not None else torch.eye(4)
        if len(previous) == 1 or not self.tracking.config.constant_velocity or self.motion_reset:
            return previous[-1].clone()
        return constant_velocity(previous[1], previous[0])

    def step(self, state: SLAMState, optimiser: MapOptimiser, frame: Frame, hooks: SLAMHooks | None = None) -> None:
        """Process ``frame``: reads and writes ``state``, steps ``optimiser``, tells ``hooks``.

        With concurrency on, the frame is tracked here against the map as it is, and its map side
        (allocation, mapping, keyframing, BA) is queued for the worker thread; the first frame, which has
        no map to track against, runs whole."""
        start = time.perf_counter()
        if not self.skip_without_depth(state, frame):
            self.run_phases(state, optimiser, frame, hooks or SLAMHooks())
        self.frames_done += 1
        self.frame_seconds.append(time.perf_counter() - start)

    def run_phases(self, state: SLAMState, optimiser: MapOptimiser, frame: Frame, hooks: SLAMHooks) -> None:
        self.close_pending_loop()
        if not self.concurrency.enabled or len(state.trajectory) == 0:
            self.synchronise()
            self.track(state, state.scene, state.generator, frame, hooks)
            self.map_side(state, optimiser, frame, hooks)
        else:
            worker = self._worker(state, optimiser)
            worker.wait(at_most=max(0, self.concurrency.max_lag - 1))
            self.track(state, state.scene.tracking_view(), state.tracking_generator, frame, hooks)
            worker.submit(frame, hooks)

    def skip_without_depth(self, state: SLAMState, frame: Frame) -> bool:
        """A frame with (almost) no valid depth cannot be tracked or mapped: it keeps the motion model's pose,
        with a warning. Without depth in the first frame there is nothing to start from: an error."""
        valid = int((frame.depth > 0).sum())
        if valid >= MIN_DEPTH_FRACTION * frame.depth.numel():
            return False
        what = f"{frame.describe()}: {valid} of {frame.depth.numel()} pixels have depth"
        if len(state.trajectory) == 0:
            raise DataError(f"{what}; the first frame needs depth to start the map (are these depth images, "
                            "16-bit with 0 = no measurement?)")
        warnings.warn(f"{what}; its pose is extrapolated and it is not mapped", DataWarning, stacklevel=3)
        state.trajectory.record(frame, self.initial_pose(state, frame))
        return True

    def track(self, state: SLAMState, scene: Scene, generator: torch.Generator, frame: Frame,
              hooks: SLAMHooks) -> None:
        """The initial pose, tracking against ``scene`` (skipped at the first frame), the pose recorded."""
        first = len(state.trajectory) == 0
        if self.tracking.config.ground_truth_poses:
            if frame.pose is None or not bool(torch.isfinite(frame.pose).all()):
                raise DataError(f"{frame.describe()} has no ground-truth pose; tracking.ground_truth_poses needs "
                                "one for every frame")
            state.trajectory.record(frame, frame.pose.clone())
            return
        pose = self.initial_pose(state, frame)
        if not first:
            measured = None if self.odometry is None else self.odometry.pose(frame, pose, state.trajectory)
            pose = pose if measured is None else measured
            hooks.on_tracking_start(frame)
            if self.observed is not None:
                self.observed.update(state.keyframes, state.trajectory)
            self.tracking.setup(scene, self.tracking_objective, frame, pose, generator,
                                no_velocity=len(state.trajectory) == 1, observed=self.observed)
            tracked = self.tracking.run()
            self.motion_reset = False
            if self.tracking_watch.suspect(tracked):
                tracked = self.relocalise(state, scene, generator, frame, tracked)
            self.tracking_watch.check(frame, tracked)
            pose = tracked.pose
        state.trajectory.record(frame, pose)
        if not first:
            hooks.on_tracking_end(frame, tracked)

    def relocalise(self, state: SLAMState, scene: Scene, generator: torch.Generator, frame: Frame,
                   lost: TrackingResult) -> TrackingResult:
        """Track ``frame`` again from each verified keyframe pose, most inliers first, until one's loss is back
        to normal; if none is, the lost result stands."""
        for candidate in self.relocaliser.propose(state, frame):
            self.tracking.setup(scene, self.tracking_objective, frame, candidate.pose, generator)
            attempt = self.tracking.run()
            if self.tracking_watch.suspect(attempt):
                continue
            warnings.warn(f"{frame.describe()}: tracking was lost; relocalised against keyframe "
                          f"{candidate.keyframe} ({candidate.registration.inliers} inliers)", DataWarning, stacklevel=3)
            self.relocaliser.relocalised.append(frame.index)
            self.motion_reset = True
            return TrackingResult(lost.losses + attempt.losses, lost.iterations + attempt.iterations,
                                  lost.seconds + attempt.seconds, attempt.pose, lost.watched + attempt.watched)
        return lost

    def map_side(self, state: SLAMState, optimiser: MapOptimiser, frame: Frame, hooks: SLAMHooks) -> None:
        """Allocation, mapping, keyframing and BA for a tracked ``frame``."""
        first = len(state.scene.multimap) == 0
        bound = self.allocation.new_bound(state.scene.multimap, frame, state.trajectory.pose(frame.index),
                                          state.generator)
        if bound is not None:
            state.scene.multimap.add_submap(bound, anchor=frame.index)
            optimiser.add_submap(len(state.scene.multimap) - 1)
            hooks.on_submap_added(len(state.scene.multimap) - 1)
        created = bound is not None

        if first or created or frame.index % self.mapping.config.every == 0:
            hooks.on_mapping_start(frame)
            self.mapping.setup(state, self.mapping_objective, optimiser, frame, first, created)
            hooks.on_mapping_end(frame, self.mapping.run())

        if self.keyframing.due(frame.index, created or first, state.keyframes):
            state.keyframes.add(frame, self.keyframing.pixels, state.generator)
            if self.odometry is not None:
                self.odometry.remember(frame)
            self.relocaliser.add_keyframe(state, frame)
            hooks.on_keyframe_added(frame.index)
            edges = self.loop_closer.detect(state, frame)
            state.loop_edges.extend(edges)
            if edges and self.loop_closer.due(edges[-1]):
                self.pending_loop = (state, optimiser, frame, edges[-1], hooks)
                if self.worker is None:  # the map side runs on this thread: nothing tracks meanwhile
                    self.close_pending_loop()

        if self.bundle_adjustment.due(frame.index, len(state.keyframes)):
            hooks.on_bundle_adjustment_start(frame)
            self.bundle_adjustment.setup(state, self.mapping_objective, optimiser)
            hooks.on_bundle_adjustment_end(frame, self.bundle_adjustment.run())

    def close_pending_loop(self) -> None:
        """Close the loop found last (if any): pose graph, sub-maps moved, then the settling BA."""
        if self.pending_loop is None:
            return
        self.synchronise()
        state, optimiser, frame, edge, hooks = self.pending_loop
        self.pending_loop = None
        start = time.perf_counter()
        max_translation, max_rotation, moved = self.loop_closer.close(state, state.loop_edges)
        if self.observed is not None:  # the keyframes moved with their sub-maps
            self.observed.reset()
        graph_seconds = time.perf_counter() - start
        self.settle.setup(state, self.mapping_objective, optimiser)
        settled = self.settle.run()
        seconds = time.perf_counter() - start
        self.loop_closer.record(frame, edge, seconds, graph_seconds, (max_translation, max_rotation))
        warnings.warn(f"{frame.describe()}: loop closed against keyframe {edge.match} ({edge.inliers} inliers, "
                      f"{edge.translation_gap * 100:.1f} cm / {edge.rotation_gap:.1f} deg of drift; {seconds:.1f} s)",
                      DataWarning, stacklevel=2)
        hooks.on_loop_closed(frame, LoopClosureResult(settled.losses, settled.iterations, seconds, edge,
                                                      max_translation, max_rotation, moved, graph_seconds))

    def _worker(self, state: SLAMState, optimiser: MapOptimiser) -> MappingWorker:
        if self.worker is None:
            # The cores are split between tracking (this thread) and mapping (the worker) until close().
            self.threads_before = torch.get_num_threads()
            threads = max(1, self.threads_before // 2)
            torch.set_num_threads(threads)
            self.worker = MappingWorker(lambda frame, hooks: self.map_side(state, optimiser, frame, hooks), threads)
        return self.worker

    def synchronise(self) -> None:
        """Wait until the worker has mapped every tracked frame (a consistent state: checkpoints, outputs)."""
        if self.worker is not None:
            self.worker.wait()

    def close(self) -> None:
        """Finish the queued frames, stop the worker thread (a later step starts a new one) and give this
        thread its cores back."""
        if self.worker is not None:
            self.worker.wait()
            self.close_pending_loop()
            self.worker.close()
            self.worker = None
            torch.set_num_threads(self.threads_before)

    def state_dict(self) -> dict:
        self.synchronise()
        self.close_pending_loop()  # as the next frame would, before tracking: the checkpoint holds no pending loop
        return {
            "frames_done": self.frames_done,
            "frame_seconds": list(self.frame_seconds),
            "tracking": self.tracking.state_dict(),
            "mapping": self.mapping.state_dict(),
            "bundle_adjustment": self.bundle_adjustment.state_dict(),
            "allocation": self.allocation.state_dict(),
            "relocalisation": self.relocaliser.state_dict(),
            "loop_closure": self.loop_closer.state_dict(),
            "motion_reset": self.motion_reset,
            "odometry": self.odometry.state_dict() if self.odometry is not None else None,
            "observed": self.observed.state_dict() if self.observed is not None else None,
        }

    def load_state_dict(self, state: dict) -> None:
        self.frames_done = state["frames_done"]
        self.frame_seconds = list(state["frame_seconds"])
        self.tracking.load_state_dict(state["tracking"])
        self.mapping.load_state_dict(state["mapping"])
        self.bundle_adjustment.load_state_dict(state["bundle_adjustment"])
        self.allocation.load_state_dict(state["allocation"])
        self.relocaliser.load_state_dict(state.get("relocalisation", {"relocalised": []}))  # older checkpoints
        self.motion_reset = state.get("motion_reset", False)
        if self.odometry is not None:
            self.odometry.load_state_dict(state.get("odometry") or {})
        if self.observed is not None:
            self.observed.load_state_dict(state.get("observed") or {})
        self.loop_closer.load_state_dict(state.get("loop_closure", {"closures": []}))
