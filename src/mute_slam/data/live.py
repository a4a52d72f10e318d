"""Frames from a live sensor, which does not wait for SLAM: the newest frame wins, the others are dropped."""

from __future__ import annotations

import dataclasses
import threading
from typing import Callable

from mute_slam.errors import DataError
from mute_slam.structures import Frame


class LiveStream:
    """The dataloader of a live source. A reader thread takes frames from ``read`` as fast as the sensor
    delivers them into a one-frame slot; SLAM gets the frame in the slot when it asks, and a frame replaced
    before SLAM took it counts as dropped. :meth:`stop` (Ctrl-C) ends the stream after the frame in progress.

    Args:
        read: ``read(i)`` is the sensor's next frame (it blocks until there is one); ``i`` counts the frames
            the sensor delivered.
        max_frames: end after this many frames SLAM processed (None: until stopped).
        timeout: seconds SLAM waits for a frame before the stream is declared dead.
    """

    def __init__(self, read: Callable[[int], Frame], max_frames: int | None = None, timeout: float = 10.0) -> None:
        self.read, self.max_frames, self.timeout = read, max_frames, timeout
        self.position = 0  # frames handed to SLAM
        self.received = 0  # frames the sensor delivered
        self.dropped = 0
        self.stopped = False  # by the user (Ctrl-C): the run's status says so
        self._ended = False  # max_frames reached
        self._slot: Frame | None = None
        self._error: BaseException | None = None
        self._changed = threading.Condition()
        self._reader: threading.Thread | None = None

    def __len__(self) -> int:
        if self.max_frames is None:
            raise TypeError("a live stream has no length")  # Lightning then runs until the stream ends
        return self.max_frames

    def _read_forever(self) -> None:
        try:
            while not (self.stopped or self._ended):
                frame = self.read(self.received)
                with self._changed:
                    self.dropped += self._slot is not None
                    self._slot = frame
                    self.received += 1
                    self._changed.notify_all()
        except BaseException as error:  # the sensor failed: SLAM sees it at its next frame
            with self._changed:
                self._error = error
                self._changed.notify_all()

    def __iter__(self):
        if self._reader is None:
            self._reader = threading.Thread(target=self._read_forever, name="live-sensor", daemon=True)
            self._reader.start()
        while not self.stopped and (self.max_frames is None or self.position < self.max_frames):
            with self._changed:
                if not self._changed.wait_for(lambda: self._slot is not None or self._error or self.stopped,
                                              self.timeout):
                    raise DataError(f"the live sensor delivered no frame for {self.timeout:.0f} s")
                if self._error is not None:
                    raise self._error
                if self.stopped:
                    return
                frame, self._slot = self._slot, None
            # SLAM numbers frames by what it processed; the sensor's own count is in ``received``
            frame = dataclasses.replace(frame, index=self.position)
            self.position += 1
            yield frame
        self._ended = True  # the reader thread stops at its next frame

    def stop(self) -> None:
        with self._changed:
            self.stopped = True
            self._changed.notify_all()

    def state_dict(self) -> dict:
        return {"position": self.position, "dropped": self.dropped}

    def load_state_dict(self, state: dict) -> None:
        """A live sensor cannot rewind: a resumed run goes on with the frames arriving now."""
        self.position, self.dropped = int(state["position"]), int(state.get("dropped", 0))
