"""Keyframing: an always-on, state-changing callback the SLAM loop calls after mapping."""

from __future__ import annotations

from typing import Any

from mute_slam.callbacks.slam_callback import SLAMCallback
from mute_slam.structures import Frame


class Keyframing(SLAMCallback):
    """Every ``every``-th frame becomes a keyframe, and so does every frame that created a sub-map.

    Keyframes keep ``pixels`` random valid pixels each (see :class:`mute_slam.keyframes.KeyframeStore`),
    so thousands of them fit in memory.

    Args:
        every: keyframe interval in frames (paper/reference: 5; Apartment 10).
        pixels: pixels stored per keyframe.
    """

    def __init__(self, every: int = 5, pixels: int = 8192) -> None:
        if every < 1 or pixels < 1:
            raise ValueError(f"keyframes.every and keyframes.pixels must be >= 1, got {every}, {pixels}")
        self.every, self.pixels = every, pixels

    def update(self, trainer: Any, pl_module: Any, frame: Frame, created_submap: bool) -> bool:
        """Add ``frame`` if it is due; returns whether it was added."""
        if frame.index in pl_module.keyframes or not (created_submap or frame.index % self.every == 0):
            return False
        pl_module.keyframes.pixels_per_keyframe = self.pixels
        pl_module.keyframes.add(frame, pl_module.generator)
        pl_module.dispatch("on_keyframe_added", frame.index)
        return True
