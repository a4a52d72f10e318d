"""A warning when tracking probably lost the camera, so a user knows which frame to look at."""

from __future__ import annotations

import statistics
import warnings
from collections import deque

from mute_slam.errors import DataWarning
from mute_slam.hooks import TrackingResult
from mute_slam.structures import Frame


class TrackingWatch:
    """Compares each frame's tracking loss (its lowest over the iterations) with the median of the frames before.
    A loss ``factor`` times that median means the camera moved further than tracking could follow (or the view
    left the map): the pose, and the map built from it, are likely wrong from there. It warns once when that
    starts and once when the loss is back to normal, and counts the frames in between (``metrics.json``).

    The loss it reads leaves out the terms that say they are not watched (``Loss.watched``: the free-space term,
    which rises at the right pose where the camera enters space the map has not learned; the room in the
    Replica layout warned at frames 61-65 of every run, the poses as good as their neighbours'). On the
    synthetic room the loss of a normal frame stayed within 4x the median of the 20 before it.

    Args:
        factor: how many times the recent median counts as lost (0 = off).
        window: frames in the median.
        warmup: frames needed before judging.
    """

    def __init__(self, factor: float = 8.0, window: int = 20, warmup: int = 5) -> None:
        self.factor, self.warmup = factor, warmup
        self.recent: deque[float] = deque(maxlen=window)
        self.lost_frames: list[int] = []
        self.streak = 0  # suspect frames in a row

    def _typical(self) -> float | None:
        return statistics.median(self.recent) if len(self.recent) >= self.warmup else None

    @staticmethod
    def _loss(result: TrackingResult) -> float | None:
        values = result.watched or result.losses
        return min(values) if values else None

    def suspect(self, result: TrackingResult) -> bool:
        """Whether ``result`` would count as lost (judges without recording anything)."""
        loss, typical = self._loss(result), self._typical()
        return bool(self.factor and loss is not None and typical is not None and loss > self.factor * typical)

    def check(self, frame: Frame, result: TrackingResult) -> bool:
        """Judge ``frame``; returns whether it counts as lost."""
        loss, typical = self._loss(result), self._typical()
        if not self.factor or loss is None:
            return False
        lost = self.suspect(result)
        if lost and not self.streak:
            warnings.warn(f"{frame.describe()}: tracking loss {loss:.3g} is {loss / typical:.0f}x the recent median "
                          f"({typical:.3g}): the camera may have moved too fast and tracking may be lost; the pose "
                          "and the map from here on are suspect", DataWarning, stacklevel=2)
        elif self.streak and not lost:
            warnings.warn(f"{frame.describe()}: tracking loss back to normal after {self.streak} suspect frame(s)",
                          DataWarning, stacklevel=2)
        if lost:
            self.streak += 1
            self.lost_frames.append(frame.index)
        else:
            self.streak = 0
            self.recent.append(loss)  # a lost frame's loss would raise the median and hide the next ones
        return lost
