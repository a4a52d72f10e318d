"""User-facing errors: one line naming the file or option, what is wrong and what to do, and an exit status
(2 bad input, 1 the environment: a read-only or full disk)."""

from __future__ import annotations

import errno

SAVE_DIR = "--trainer.logger.init_args.save_dir"
_WRITE_HINTS = {
    errno.EROFS: f"write the run elsewhere ({SAVE_DIR})",
    errno.ENOSPC: f"free some space or write the run elsewhere ({SAVE_DIR})",
    errno.EDQUOT: f"free some space or write the run elsewhere ({SAVE_DIR})",
    errno.EFBIG: "a file-size limit (ulimit -f) stopped the write",
}
ENVIRONMENT_ERRNOS = set(_WRITE_HINTS) | {errno.EACCES, errno.EPERM, errno.EIO}


class DataError(ValueError):
    """Bad input data or options: the message names the file or option and what is wrong."""


class DataWarning(UserWarning):
    """Suspicious input data (for example a depth scale that puts the scene at 200 m)."""


class RunError(Exception):
    """A command failed for a reason the user can act on; ``code`` is the exit status."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.code = code


def user_error(error: BaseException) -> tuple[str, int] | None:
    """(one-line message, exit status) of an error the user can act on; None for a bug (show its traceback)."""
    if isinstance(error, RunError):
        return str(error), error.code
    if isinstance(error, DataError):
        return str(error), 2
    if isinstance(error, OSError) and error.errno in ENVIRONMENT_ERRNOS:
        where = f"{error.filename}: " if error.filename else ""
        hint = _WRITE_HINTS.get(error.errno)
        return f"{where}{error.strerror}" + (f"; {hint}" if hint else ""), 1
    return None
