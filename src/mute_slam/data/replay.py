"""Replaying a recorded sequence as a live sensor delivers it: at the recorded rate, whatever SLAM's speed."""

from __future__ import annotations

import time
from typing import Callable


class RealtimeReplay:
    """Which frame a live sensor would hand over next. The sequence's clock starts with the first frame
    served; asked for the frame after one it has processed, SLAM gets the newest frame that has "arrived" by
    then (frames it was too slow for are dropped and counted), or waits for the next one if it is early.

    Args:
        seconds: the recorded time of frame ``i`` (the data set's time stamps, else ``i / fps``).
        length: frames in the sequence.
        clock, sleep: wall clock and wait (injected by tests).
    """

    def __init__(self, seconds: Callable[[int], float], length: int, clock: Callable[[], float] = time.perf_counter,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.seconds, self.length, self.clock, self.sleep = seconds, length, clock, sleep
        self.origin: tuple[float, float] | None = None  # (wall clock, sequence time) of the first frame served
        self.dropped = 0

    def next_index(self, position: int) -> int:
        """The frame to serve now, ``position`` (the next unseen one) or a later one."""
        if self.origin is None:
            self.origin = (self.clock(), self.seconds(position))
            return position
        now = self.origin[1] + self.clock() - self.origin[0]
        if self.seconds(position) > now:
            self.sleep(self.seconds(position) - now)
            return position
        newest = position
        while newest + 1 < self.length and self.seconds(newest + 1) <= now:
            newest += 1
        self.dropped += newest - position
        return newest
