"""Atomic file writes: a temporary file in the same folder, then a rename, so a kill never leaves a
half-written file in place of the previous one."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Callable


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then rename the temporary file to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def remove_stale_temporaries(folder: str | Path, suffix: str) -> None:
    """Delete the temporary files (``.<name>.*<suffix>``) of writes that a kill interrupted; call it when a run
    (re)starts, as the only writer of ``folder``."""
    folder = Path(folder)
    if folder.is_dir():
        for leftover in folder.glob(f".*{suffix}"):
            leftover.unlink()


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(text))


def atomic_write_json(path: str | Path, data) -> Path:
    return atomic_write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")
