"""The base of every mute-slam callback: a Lightning ``Callback`` with SLAM phase and event hooks."""

from __future__ import annotations

from typing import Any

from lightning.pytorch import Callback


class SLAMCallback(Callback):
    """Declares the SLAM hooks as documented no-ops; subclasses override the ones they need.

    Phase hooks come in pairs around each phase of a frame; event hooks fire when the map grows. Every
    hook takes ``(trainer, pl_module, ...)`` in that order.
    """

    def on_tracking_start(self, trainer: Any, pl_module: Any, frame: Any) -> None:
        """Before the pose of ``frame`` is optimised."""

    def on_tracking_end(self, trainer: Any, pl_module: Any, frame: Any) -> None:
        """After tracking: ``pl_module`` holds the frame's estimated pose."""

    def on_mapping_start(self, trainer: Any, pl_module: Any, frame: Any) -> None:
        """Before a mapping run."""

    def on_mapping_end(self, trainer: Any, pl_module: Any, frame: Any) -> None:
        """After a mapping run."""

    def on_bundle_adjustment_start(self, trainer: Any, pl_module: Any, frame: Any) -> None:
        """Before a global bundle adjustment."""

    def on_bundle_adjustment_end(self, trainer: Any, pl_module: Any, frame: Any) -> None:
        """After a global bundle adjustment (refined poses are written back)."""

    def on_submap_added(self, trainer: Any, pl_module: Any, submap_index: int) -> None:
        """A sub-map was created (its parameters already joined the map optimiser)."""

    def on_keyframe_added(self, trainer: Any, pl_module: Any, frame_index: int) -> None:
        """A frame joined the keyframe store."""
