"""``atomic_path``: write a file so that readers only ever see a complete version.

The new content goes to a temporary file in the same directory, which is flushed to
disk and then renamed over the target with ``os.replace`` (atomic on POSIX and Windows
within one file system). Killing the writer at any moment leaves either the previous
complete file or the new one, never a mix; a stale temporary file is overwritten by
the next write.
"""

import contextlib
import os


@contextlib.contextmanager
def atomic_path(path):
    """Context manager yielding a temporary path to write; on success it replaces
    ``path`` (fsynced), on error it is removed and ``path`` is left as it was."""
    path = os.fspath(path)
    folder, name = os.path.split(os.path.abspath(path))
    tmp = os.path.join(folder, f".{name}.tmp")
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise
    with contextlib.suppress(OSError):   # make the rename itself durable
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
