"""The sweep's progress: a line whenever a run starts or ends, with counts and the time still to go."""

from __future__ import annotations

import sys
import threading
import time

from mute_slam.benchmark.suite import RunSpec


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class SweepProgress:
    """Counts runs done (this sweep or an earlier one), running, failed and to go; the ETA assumes the runs
    still to go take as long as those finished in this sweep, ``slots`` at a time."""

    def __init__(self, total: int, slots: int, stream=None) -> None:
        self.total, self.slots = total, max(1, slots)
        self.done = self.failed = self.running = self.skipped_runs = 0
        self.durations: list[float] = []
        self.started = time.monotonic()
        self.stream = stream or sys.stderr
        self._lock = threading.Lock()  # the local backend's threads report at once

    def skipped(self, spec: RunSpec, why: str) -> None:
        """A run not started: done by an earlier sweep, or without data."""
        with self._lock:
            self.done += why == "done earlier"
            self.skipped_runs += why != "done earlier"
            self._line(f"{why}: {spec.name}")

    def start(self, spec: RunSpec) -> None:
        with self._lock:
            self.running += 1
            self._line(f"running: {spec.name}")

    def end(self, spec: RunSpec, record: dict) -> None:
        with self._lock:
            self._end(spec, record)

    def _end(self, spec: RunSpec, record: dict) -> None:
        self.running -= 1
        if record["status"] == "interrupted":  # it continues from its checkpoint next time
            self._line(f"interrupted: {spec.name}")
            return
        if record["status"] == "failed":
            self.failed += 1
            self._line(f"FAILED: {spec.name}: {record['error']}")
            return
        self.done += 1
        self.durations.append(record.get("wall_s") or 0.0)
        metrics = record.get("metrics", {})
        ate = metrics.get("ate_rmse_m")
        said = f"ATE {ate * 100:.2f} cm, " if ate is not None else ""
        self._line(f"done: {spec.name} ({said}{metrics.get('seconds_per_frame') or 0:.2f} s/frame, "
                   f"{_duration(record.get('wall_s') or 0)})")

    def left(self) -> int:
        """Runs not started, or interrupted."""
        return self.total - self.done - self.failed - self.running - self.skipped_runs

    def eta(self) -> str:
        left = self.left()
        if not self.durations:
            return "ETA ?" if left + self.running else "ETA 0s"
        mean = sum(self.durations) / len(self.durations)
        return f"ETA {_duration(mean * (left + self.running) / self.slots)}"

    def _line(self, what: str) -> None:
        counts = f"{self.done}/{self.total} done, {self.running} running, {self.failed} failed, {self.left()} to go"
        counts += f", {self.skipped_runs} without data" if self.skipped_runs else ""
        print(f"[{counts}, {self.eta()}] {what}", file=self.stream, flush=True)

    def summary(self) -> str:
        without = f", {self.skipped_runs} without data" if self.skipped_runs else ""
        return (f"{self.done} of {self.total} runs done, {self.failed} failed{without}, "
                f"{_duration(time.monotonic() - self.started)}")
