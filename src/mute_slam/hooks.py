"""What the SLAM loop tells observers: one typed call per event, and what each phase produced.

The loop knows nothing of Lightning; under a Trainer, :class:`mute_slam.callbacks.CallbackHooks` forwards
these calls to the Trainer's :class:`mute_slam.callbacks.SLAMCallback`s with ``(trainer, pl_module, ...)`` in
front.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

from mute_slam.structures import Frame, LoopEdge


@dataclass
class PhaseResult:
    """What one run of a phase produced.

    Args:
        losses: the objective at every iteration that had rays to render.
        iterations: iterations run.
        seconds: wall time of the phase.
    """

    losses: list[float]
    iterations: int
    seconds: float


@dataclass
class TrackingResult(PhaseResult):
    """Args:
        pose: the tracked camera-to-world pose (the lowest-loss iterate).
        watched: at every iteration in ``losses``, the sum of the terms the lost-camera watch counts (empty:
            it reads ``losses``).
    """

    pose: torch.Tensor
    watched: list[float] = field(default_factory=list)


@dataclass
class LoopClosureResult(PhaseResult):
    """A closed loop; ``losses``, ``iterations`` are the settling BA's, ``seconds`` the whole closure's.

    Args:
        edge: the loop that was closed.
        max_translation, max_rotation: the largest correction of a keyframe pose (m, degrees).
        submaps_moved: sub-maps that moved with their anchor keyframe.
        graph_seconds: time spent in the pose graph.
    """

    edge: LoopEdge
    max_translation: float
    max_rotation: float
    submaps_moved: list[int]
    graph_seconds: float


class SLAMHooks:
    """Observer of the SLAM loop; every hook is a documented no-op, override the ones you need."""

    def on_tracking_start(self, frame: Frame) -> None:
        """Before the pose of ``frame`` is optimised."""

    def on_tracking_end(self, frame: Frame, result: TrackingResult) -> None:
        """After tracking; the pose is already in the trajectory."""

    def on_mapping_start(self, frame: Frame) -> None:
        """Before a mapping run."""

    def on_mapping_end(self, frame: Frame, result: PhaseResult) -> None:
        """After a mapping run (refined window poses are written back)."""

    def on_bundle_adjustment_start(self, frame: Frame) -> None:
        """Before a global bundle adjustment."""

    def on_bundle_adjustment_end(self, frame: Frame, result: PhaseResult) -> None:
        """After a global bundle adjustment (refined poses are written back)."""

    def on_submap_added(self, submap_index: int) -> None:
        """A sub-map was created (its parameters already joined the map optimiser)."""

    def on_keyframe_added(self, frame_index: int) -> None:
        """A frame joined the keyframe store."""

    def on_loop_closed(self, frame: Frame, result: LoopClosureResult) -> None:
        """A loop was closed at ``frame``: poses corrected, sub-maps moved, the map settled."""
