"""Run one :class:`RunSpec` to a result: the worker process with its thread budget, a log, and retries.

Both backends call :func:`execute` (the Ray backend on the node that runs the task). A run whose
``result.json`` carries its key is done (:func:`done_result`) and the sweep does not start it; a crashed or
killed run is started again and its fit continues from ``last.ckpt``; an input error (exit status 2) is
reported at once, as retrying it would fail the same way.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from mute_slam.atomic import atomic_write_json
from mute_slam.benchmark.worker import RESULT, SPEC
from mute_slam.benchmark.suite import RunSpec

LOG = "log.txt"
_running: set[subprocess.Popen] = set()  # worker processes of this sweep, for stop_all()
_stopping = threading.Event()


def stop_all() -> None:
    """Ctrl-C of the sweep: start no more runs and end those running (each keeps its last checkpoint, so the
    next call continues it). Their processes are in sessions of their own, out of reach of the terminal's
    Ctrl-C, which would make a fit stop as if its sequence had ended."""
    _stopping.set()
    for process in list(_running):
        process.terminate()


def done_result(spec: RunSpec, folder: Path) -> dict | None:
    """The stored result of a finished run with this key, else None."""
    path = folder / RESULT
    if not path.is_file():
        return None
    try:
        stored = json.loads(path.read_text())
    except json.JSONDecodeError:
        return None
    return stored if stored.get("key") == spec.key else None


def unfinished(spec: RunSpec, status: str, error: str, attempts: int, wall_s: float | None) -> dict:
    """The record of a run that did not finish (``failed`` or ``interrupted``)."""
    return {"status": status, "error": error, "attempts": attempts, "wall_s": wall_s, "key": spec.key,
            "metrics": {}, "eval": {}}


def execute(spec: RunSpec, folder: Path, retries: int = 1) -> dict:
    """Run ``spec`` in ``folder`` and return its record: ``status`` (finished, failed), ``error``,
    ``attempts``, ``wall_s`` and the stored ``metrics``/``eval``. (The sweep skips runs that are done.)"""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_json(folder / SPEC, spec.to_dict())
    start, error, attempt = time.monotonic(), "", 0
    for attempt in range(1, retries + 2):
        if _stopping.is_set():
            return unfinished(spec, "interrupted", "the sweep was interrupted", attempt - 1, time.monotonic() - start)
        code = _run_worker(spec, folder, attempt)
        stored = done_result(spec, folder)
        if code == 0 and stored is not None:
            wall = time.monotonic() - start
            atomic_write_json(folder / RESULT, {**stored, "wall_s": wall, "attempts": attempt})
            return {"status": "finished", "error": "", **stored, "wall_s": wall, "attempts": attempt}
        error = last_error(folder / LOG, code)
        if code == 2:
            break
    return unfinished(spec, "failed", error, attempt, time.monotonic() - start)


def _run_worker(spec: RunSpec, folder: Path, attempt: int) -> int:
    env = dict(os.environ, OMP_NUM_THREADS=str(spec.threads), MKL_NUM_THREADS=str(spec.threads))
    with open(folder / LOG, "a") as log:
        log.write(f"\n=== attempt {attempt}, {time.strftime('%Y-%m-%d %H:%M:%S')}, {spec.threads} thread(s)\n")
        log.flush()
        process = subprocess.Popen([sys.executable, "-m", "mute_slam.benchmark.worker", str(folder)],
                                   stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env,
                                   start_new_session=True, preexec_fn=_die_with_parent)
        _running.add(process)
        try:
            return process.wait()
        finally:
            _running.discard(process)


def _die_with_parent() -> None:
    """A killed sweep takes its runs with it (Linux: PR_SET_PDEATHSIG), so none keeps writing unseen."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


def last_error(log: Path, code: int) -> str:
    """The one-line error the run printed (``mute-slam fit: error: ...``), or how the process ended."""
    lines = log.read_text(errors="replace").splitlines() if log.is_file() else []
    errors = [line.strip() for line in lines if ": error: " in line or line.startswith("mute-slam: error")]
    if errors:
        return errors[-1]
    if code < 0:
        return f"killed by signal {signal.Signals(-code).name}"
    tail = [line.strip() for line in lines if line.strip()]
    return f"exit status {code}" + (f": {tail[-1]}" if tail else "")
