"""The loop template every SLAM phase follows (after Lightning's loops, on public API only)."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass


@dataclass
class Progress:
    """Counters of a loop, saved in checkpoints.

    Args:
        runs: completed runs (one per frame for tracking, per mapping call, per BA).
        iterations: optimisation iterations over all runs.
    """

    runs: int = 0
    iterations: int = 0


class Loop:
    """``run()`` resets, repeats ``advance()`` until ``done``, then ends; counters live in ``progress``, the
    wall time of the last run in ``seconds``."""

    def __init__(self) -> None:
        self.progress = Progress()
        self.iteration = 0
        self.seconds = 0.0

    @property
    def done(self) -> bool:
        raise NotImplementedError

    def reset(self) -> None:
        """Prepare a run."""
        self.iteration = 0

    def advance(self) -> None:
        """One iteration."""
        raise NotImplementedError

    def on_run_end(self):
        """Finish a run and return its result."""
        return None

    def run(self):
        start = time.perf_counter()
        self.reset()
        while not self.done:
            self.advance()
            self.iteration += 1
            self.progress.iterations += 1
        self.progress.runs += 1
        self.seconds = time.perf_counter() - start
        return self.on_run_end()

    def state_dict(self) -> dict:
        return asdict(self.progress)

    def load_state_dict(self, state: dict) -> None:
        self.progress = Progress(**state)
