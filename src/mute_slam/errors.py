"""User-facing error types: their messages are one line naming the file or option and what is wrong."""


class DataError(ValueError):
    """Bad input data: the message names the file or option and what is wrong."""


class DataWarning(UserWarning):
    """Suspicious input data (for example a depth scale that puts the scene at 200 m)."""
