"""``Histogram``: a probability density with per-bin standard errors.

Observables that measure a distribution keep one normalised histogram per snapshot;
the result is their mean after the steady-state cut, with the blocking error of each
bin's time series (``granflow.statistics``).
"""

import functools

import attrs
import numpy as np

from .. import statistics


@attrs.frozen(eq=False)
class Histogram:
    """edges (bins + 1,), density (bins,) (integrates to the fraction of samples inside
    the range), error (bins,), n_samples and cut (snapshots used / dropped), units of
    the variable."""

    edges: np.ndarray
    density: np.ndarray
    error: np.ndarray
    n_samples: int = 0
    cut: int = 0
    units: str = "1"

    @property
    def centres(self):
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @classmethod
    def from_samples(cls, edges, densities, cut=0, units="1"):
        """Mean and blocking error of per-snapshot densities (samples, bins)."""
        edges = np.asarray(edges, dtype=float)
        d = np.asarray(densities, dtype=float).reshape(-1, len(edges) - 1)
        tail = d[min(cut, len(d)):]
        nbins = len(edges) - 1
        if len(tail) == 0:
            nan = np.full(nbins, np.nan)
            return cls(edges, nan, nan, 0, cut, units)
        dens = np.empty(nbins)
        err = np.empty(nbins)
        for k in range(nbins):
            dens[k], err[k] = statistics.block_error(tail[:, k])
        return cls(edges, dens, err, len(tail), cut, units)

    def to_hdf5(self, group):
        """Write edges, density and error as datasets of ``group`` (an h5py group)."""
        for name in ("edges", "density", "error"):
            ds = group.create_dataset(name, data=getattr(self, name))
            ds.attrs["units"] = self.units if name == "edges" else f"1/({self.units})"
        group.attrs["n_samples"] = self.n_samples
        group.attrs["cut"] = self.cut


def density(values, edges):
    """Normalised histogram of ``values`` (1D; of a 2D array, one per row, all in one
    pass): counts / (finite values * bin width).

    Bin k counts edges[k] <= v < edges[k + 1], the last bin also v = edges[-1] (the bins
    of ``np.histogram``, so the same counts); values outside the edges count in the
    normalisation only, non-finite ones not at all. ``edges`` increasing.
    """
    values = np.asarray(values, dtype=float)
    rows = np.atleast_2d(values)
    bins = len(edges) - 1
    k = np.searchsorted(edges[:-1], rows, side="right") - 1   # edges[k] <= v
    inside = (k >= 0) & (rows <= edges[-1])                    # (nan is not)
    k += np.arange(0, len(rows) * bins, bins)[:, None]         # row r: bins r*bins ...
    counts = np.bincount(k[inside], minlength=len(rows) * bins).reshape(len(rows), bins)
    finite = np.maximum(np.isfinite(rows).sum(axis=1), 1)
    out = counts / (finite[:, None] * (edges[1:] - edges[:-1]))
    return out if values.ndim == 2 else out[0]


@functools.cache
def uniform_edges(low, high, bins):
    """``bins`` + 1 equally spaced edges from ``low`` to ``high`` (``np.linspace``),
    made once per set of arguments and read-only."""
    edges = np.linspace(low, high, bins + 1)
    edges.flags.writeable = False
    return edges
