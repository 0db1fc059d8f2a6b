"""HDF5 run files: one file per run, rewritten atomically at every checkpoint.

``write_run`` writes a run (``layout`` lists every group, dataset and attribute;
docs/format.md documents them with units), ``load`` reads its ``Results`` back and
``read_simulation`` rebuilds a ``Simulation`` that continues it bit for bit.
"""

from .atomic import atomic_path
from .errors import RunFileError
from .read import load, read_simulation
from .write import write_run

__all__ = ["RunFileError", "atomic_path", "load", "read_simulation", "write_run"]
