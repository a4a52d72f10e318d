"""The map side of the SLAM loop on a thread of its own: frames queue up and are processed in order."""

from __future__ import annotations

import atexit
import queue
import threading
from typing import Callable

import torch

from mute_slam.runtime import configure_cpu


class MappingWorker:
    """Runs ``work(*item)`` for every submitted item, in order, on one worker thread with ``threads``
    intra-op threads. An exception stops the worker; :meth:`wait` raises it in the caller."""

    def __init__(self, work: Callable[..., None], threads: int) -> None:
        self.work, self.threads = work, threads
        self.items: queue.Queue = queue.Queue()
        self.pending = 0
        self.error: BaseException | None = None
        self.changed = threading.Condition()
        self.thread = threading.Thread(target=self._run, name="mute-slam-mapping", daemon=True)
        self.thread.start()
        atexit.register(self.close)  # a library user who never calls close() still exits cleanly

    def submit(self, *item) -> None:
        with self.changed:
            self.pending += 1
        self.items.put(item)

    def wait(self, at_most: int = 0) -> None:
        """Block until at most ``at_most`` items are pending."""
        with self.changed:
            while self.pending > at_most and self.error is None:
                self.changed.wait()
        if self.error is not None:
            raise self.error

    def close(self) -> None:
        """Stop after the queued items (idempotent)."""
        if self.thread.is_alive():
            self.items.put(None)
            self.thread.join()
        atexit.unregister(self.close)

    def _run(self) -> None:
        torch.set_num_threads(self.threads)
        configure_cpu()  # flush-to-zero is per thread
        while (item := self.items.get()) is not None:
            try:
                if self.error is None:
                    self.work(*item)
            except BaseException as error:  # noqa: BLE001 - handed to the caller of wait()
                self.error = error
            with self.changed:
                self.pending -= 1
                self.changed.notify_all()
