"""The base of every mute-slam callback: a Lightning ``Callback`` with SLAM phase and event hooks, and the
bridge that forwards the SLAM loop's typed hook calls to the Trainer's callbacks."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from lightning.pytorch import Callback
from typing_extensions import override

from mute_slam.hooks import LoopClosureResult, PhaseResult, SLAMHooks, TrackingResult
from mute_slam.structures import Frame

if TYPE_CHECKING:
    from mute_slam.mesh import MapMesh


class SLAMCallback(Callback):
    """Declares the SLAM hooks as documented no-ops; subclasses override the ones they need.

    Phase hooks come in pairs around each phase of a frame, the end hook with what the phase produced;
    event hooks fire when the map grows or a mesh is extracted. Every hook takes ``(trainer, pl_module,
    ...)`` in that order.
    """

    def on_tracking_start(self, trainer: Any, pl_module: Any, frame: Frame) -> None:
        """Before the pose of ``frame`` is optimised."""

    def on_tracking_end(self, trainer: Any, pl_module: Any, frame: Frame, result: TrackingResult) -> None:
        """After tracking: the frame's estimated pose is in the trajectory."""

    def on_mapping_start(self, trainer: Any, pl_module: Any, frame: Frame) -> None:
        """Before a mapping run."""

    def on_mapping_end(self, trainer: Any, pl_module: Any, frame: Frame, result: PhaseResult) -> None:
        """After a mapping run."""

    def on_bundle_adjustment_start(self, trainer: Any, pl_module: Any, frame: Frame) -> None:
        """Before a global bundle adjustment."""

    def on_bundle_adjustment_end(self, trainer: Any, pl_module: Any, frame: Frame, result: PhaseResult) -> None:
        """After a global bundle adjustment (refined poses are written back)."""

    def on_submap_added(self, trainer: Any, pl_module: Any, submap_index: int) -> None:
        """A sub-map was created (its parameters already joined the map optimiser)."""

    def on_keyframe_added(self, trainer: Any, pl_module: Any, frame_index: int) -> None:
        """A frame joined the keyframe store."""

    def on_loop_closed(self, trainer: Any, pl_module: Any, frame: Frame, result: LoopClosureResult) -> None:
        """A loop was closed at ``frame``: poses corrected, sub-maps moved, the map settled."""

    def on_mesh_extracted(self, trainer: Any, pl_module: Any, mesh: MapMesh, frame_index: int, final: bool) -> None:
        """:class:`MeshCheckpoint` extracted the map's mesh after ``frame_index`` (``final`` at the end)."""


class CallbackHooks(SLAMHooks):
    """The SLAM loop's observer under a Trainer: each hook goes to every :class:`SLAMCallback` in
    ``trainer.callbacks``, in their order, with ``(trainer, pl_module)`` in front."""

    def __init__(self, trainer: Any, pl_module: Any) -> None:
        self.trainer, self.pl_module = trainer, pl_module

    def callbacks(self) -> list[SLAMCallback]:
        return [c for c in self.trainer.callbacks if isinstance(c, SLAMCallback)]

    @override
    def on_tracking_start(self, frame: Frame) -> None:
        for c in self.callbacks():
            c.on_tracking_start(self.trainer, self.pl_module, frame)

    @override
    def on_tracking_end(self, frame: Frame, result: TrackingResult) -> None:
        for c in self.callbacks():
            c.on_tracking_end(self.trainer, self.pl_module, frame, result)

    @override
    def on_mapping_start(self, frame: Frame) -> None:
        for c in self.callbacks():
            c.on_mapping_start(self.trainer, self.pl_module, frame)

    @override
    def on_mapping_end(self, frame: Frame, result: PhaseResult) -> None:
        for c in self.callbacks():
            c.on_mapping_end(self.trainer, self.pl_module, frame, result)

    @override
    def on_bundle_adjustment_start(self, frame: Frame) -> None:
        for c in self.callbacks():
            c.on_bundle_adjustment_start(self.trainer, self.pl_module, frame)

    @override
    def on_bundle_adjustment_end(self, frame: Frame, result: PhaseResult) -> None:
        for c in self.callbacks():
            c.on_bundle_adjustment_end(self.trainer, self.pl_module, frame, result)

    @override
    def on_submap_added(self, submap_index: int) -> None:
        for c in self.callbacks():
            c.on_submap_added(self.trainer, self.pl_module, submap_index)

    @override
    def on_keyframe_added(self, frame_index: int) -> None:
        for c in self.callbacks():
            c.on_keyframe_added(self.trainer, self.pl_module, frame_index)

    @override
    def on_loop_closed(self, frame: Frame, result: LoopClosureResult) -> None:
        for c in self.callbacks():
            c.on_loop_closed(self.trainer, self.pl_module, frame, result)

    def on_mesh_extracted(self, mesh: MapMesh, frame_index: int, final: bool) -> None:
        for c in self.callbacks():
            c.on_mesh_extracted(self.trainer, self.pl_module, mesh, frame_index, final)
