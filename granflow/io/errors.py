"""``RunFileError``: a run file is missing, unreadable, corrupt or does not fit."""

from ..errors import GranflowError


class RunFileError(GranflowError, ValueError):
    """A run file cannot be used; the message names the file and the reason."""
