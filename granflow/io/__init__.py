"""HDF5 run files: one file per run, rewritten atomically at every checkpoint.

``RunFile`` is a run's output (``layout`` lists every group, dataset and attribute it
writes; docs/format.md documents them with units), ``load`` reads a file's ``Results``
back; ``granflow.resume`` continues its run bit for bit.
"""

from .atomic import atomic_path
from .errors import RunFileError
from .read import load
from .write import RunFile

__all__ = ["RunFile", "RunFileError", "atomic_path", "load"]
