"""Atomic file writes: a temporary file in the same folder, then a rename, so a kill never leaves a
half-written file in place of the previous one.

Temporary files and folders are created with the usual modes (0666 / 0777 less the umask), not the 0600 of
:mod:`tempfile`, so a shared run folder stays readable by a colleague or a web server.
"""

from __future__ import annotations

import json
import os
import secrets
from pathlib import Path
from typing import Callable


def _temporary_name(path: Path) -> Path:
    return path.with_name(f".{path.name}.{secrets.token_hex(4)}{path.suffix}")


def temporary_file(path: Path) -> Path:
    """A new empty file beside ``path`` (mode 0666 less the umask), for a write that is renamed into place."""
    while True:
        tmp = _temporary_name(path)
        try:
            os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
            return tmp
        except FileExistsError:
            continue


def temporary_folder(path: Path) -> Path:
    """A new empty folder beside ``path`` (mode 0777 less the umask), renamed into place when complete."""
    while True:
        tmp = _temporary_name(path)
        try:
            tmp.mkdir()
            return tmp
        except FileExistsError:
            continue


def _about_temporary(error: OSError, path: Path) -> bool:
    """The error names the temporary file of ``path``, or no file (a failed write to it)."""
    return error.filename is None or Path(error.filename).name.startswith(f".{path.name}.")


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then rename the temporary file to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = None
    try:
        tmp = temporary_file(path)
        write(tmp)
        os.replace(tmp, path)
    except BaseException as error:
        if tmp is not None:
            tmp.unlink(missing_ok=True)
        if isinstance(error, OSError) and _about_temporary(error, path):
            raise OSError(error.errno, error.strerror, str(path)) from error  # the name the user knows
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
