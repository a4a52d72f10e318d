"""The runs folder ``<save_dir>/<name>/version_N``: one version per fit, reserved atomically; the newest
checkpoint for ``--ckpt_path last``; and what a failed fit leaves behind."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from mute_slam.errors import DataError

FAILED_MARKER = "FAILED"  # in a kept run folder whose fit failed: the error, one line


def versions(runs: Path) -> list[Path]:
    """The ``version_N`` folders under ``runs``, by N (oldest first)."""
    found = [(int(m.group(1)), p) for p in (runs.iterdir() if runs.is_dir() else ())
             if (m := re.fullmatch(r"version_(\d+)", p.name)) and p.is_dir()]
    return [p for _, p in sorted(found)]


def reserve_version(runs: Path) -> int:
    """Create the next free ``version_N`` folder under ``runs`` and return N. ``mkdir`` is atomic, so two
    fits started at once never share a folder."""
    runs.mkdir(parents=True, exist_ok=True)
    existing = versions(runs)
    version = int(existing[-1].name.removeprefix("version_")) + 1 if existing else 0
    while True:
        try:
            (runs / f"version_{version}").mkdir()
            return version
        except FileExistsError:
            version += 1


def latest_checkpoint(runs: Path) -> Path:
    """``checkpoints/last.ckpt`` of the most recent run under ``runs`` (``<save_dir>/<name>``)."""
    found = sorted(runs.glob("*/checkpoints/last.ckpt"), key=lambda p: p.stat().st_mtime)
    if not found:
        raise DataError(f"--ckpt_path last: no run under {runs} has checkpoints/last.ckpt (add FrameCheckpoint)")
    return found[-1]


RESULTS = ("trajectory/estimated.tum", "eval.json", "metrics.json", "checkpoints/last.ckpt", "mesh/final.ply")


def results_in(folder: Path) -> list[str]:
    """The run outputs present in ``folder`` (relative paths), most valuable first."""
    return [name for name in RESULTS if (folder / name).is_file()]


def close_failed_run(folder: Path, created: bool, message: str) -> str:
    """After a failed fit: a folder this fit created that holds no results is removed (it would list as a
    run in TensorBoard); any other is kept and marked with a ``FAILED`` file. Returns a sentence for the
    error message ("" when the folder is removed: nothing of the run was there)."""
    kept = results_in(folder) if folder.is_dir() else []
    if created and not kept:
        shutil.rmtree(folder, ignore_errors=True)
        return ""
    try:
        (folder / FAILED_MARKER).write_text(message + "\n")
    except OSError:
        pass  # the disk that failed the run may refuse this too; the message still says what is there
    return f"saved in {folder}: {', '.join(kept) or 'nothing'}"
