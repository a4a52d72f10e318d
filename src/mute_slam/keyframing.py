"""Keyframing: which frames join the keyframe database. A policy of the SLAM loop, asked after mapping."""

from __future__ import annotations

from mute_slam.errors import DataError
from mute_slam.keyframes import KeyframeStore


class Keyframing:
    """Every ``every``-th frame becomes a keyframe, and so does every frame that created a sub-map.

    Keyframes keep ``pixels`` random valid pixels each (see :class:`mute_slam.keyframes.KeyframeStore`),
    so thousands of them fit in memory.

    Args:
        every: keyframe interval in frames (paper/reference: 5; Apartment 10).
        pixels: pixels stored per keyframe.
    """

    def __init__(self, every: int = 5, pixels: int = 8192) -> None:
        if every < 1 or pixels < 1:
            raise DataError(f"keyframes.every and keyframes.pixels must be >= 1, got {every}, {pixels}")
        self.every, self.pixels = every, pixels

    def due(self, frame_index: int, created_submap: bool, keyframes: KeyframeStore) -> bool:
        return frame_index not in keyframes and (created_submap or frame_index % self.every == 0)
