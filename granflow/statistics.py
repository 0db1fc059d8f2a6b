r"""Means with standard errors from correlated time series.

A simulation observable is sampled at equally spaced times, x_1 ... x_n. The samples
are correlated, and the first ones belong to the transient from the initial state.
This module does the two things every reported number needs:

1. **Steady-state cut** (``steady_state_start``): the marginal standard error rule,
   MSER (White 1997, *Simulation* 69, 323; the batched form MSER-5 of White, Cobb &
   Spratt 2000). With batch means Z_1 ... Z_m of ``batch`` consecutive samples, the
   truncation d (in batches) minimises

   .. math:: \mathrm{MSER}(d) = \frac{1}{(m - d)^2} \sum_{i = d + 1}^{m} (Z_i - \bar Z_d)^2,
             \qquad \bar Z_d = \frac{1}{m - d} \sum_{i = d + 1}^{m} Z_i ,

   over 0 <= d <= m / 2 (a minimum in the second half means the series is too short
   to tell a transient from the steady state; the search is bounded there, as is usual).
   The first d * batch samples are dropped.

2. **Standard error of the mean** (``block_error``): Flyvbjerg & Petersen blocking
   (J. Chem. Phys. 91, 461, 1989). The series is repeatedly replaced by the means of
   neighbouring pairs, x^{(k+1)}_i = (x^{(k)}_{2i-1} + x^{(k)}_{2i}) / 2 (an odd last
   element is dropped), and at each level k with n_k blocks

   .. math:: \sigma^2_k = \frac{s_k^2}{n_k - 1}, \qquad
             s_k^2 = \frac{1}{n_k} \sum_i (x^{(k)}_i - \bar x^{(k)})^2 ,

   estimates the variance of the mean; it grows with k until the blocks are longer
   than the correlation time and then stays on a plateau (within its own relative
   error, 1 / sqrt(2 (n_k - 1))). The plateau level is chosen automatically by the
   criterion of Lee, Kim, Kim, Drummond & Needs (Phys. Rev. E 83, 066706, 2011; the
   rule of ``pyblock``): the first level whose block size B = 2^k satisfies

   .. math:: B^3 > 2 n \left(\sigma^2_k / \sigma^2_0\right)^2 ,

   which balances the bias of too-short blocks (the variance of the mean of blocks of
   length B falls short of the plateau by about 2 tau / B, tau the integrated
   correlation time) against the noise of too few blocks. Only levels with at least
   ``MIN_BLOCKS`` blocks are used. If none satisfies it (the series is shorter than a
   few tens of correlation times), the deepest usable level is reported and
   ``converged`` is False: the error is then a lower bound. Tested on AR(1) series
   (tests/test_statistics.py): the estimate is within about 5 % of the exact standard
   error on average, with a scatter of 1 / sqrt(2 (n_k - 1)) from the block count.

3. **Trend test** (``trend``): a series that still drifts after the cut (a run that
   keeps heating, say) has no steady mean, whatever its MSER cut and blocking say. The
   tail after the cut is split into halves with means m_1, m_2 and blocking errors
   e_1, e_2; the drift is z = |m_2 - m_1| / sqrt(e_1^2 + e_2^2). For a stationary
   series z is about |N(0, 1)| (a little wider, since each e_k is itself estimated
   from a few blocks), so z > ``TREND_Z`` = 4 marks the series as trending. Measured
   on AR(1) series (integrated correlation time tau; tests/test_statistics.py): false
   alarms in 0.1 % of tails 50 tau or longer, 4 % of tails of 10 tau and 10 % of tails
   of 4 tau (where the blocking errors of the halves are themselves lower bounds, and
   the tail is too short to tell a drift from a slow fluctuation). A drift of the
   tail's halves by 4 of their standard errors is caught; a noiseless linear ramp gives
   z = 6.5.

``mean_with_error`` combines them; ``function_of_means`` gives f(<x>, <y>, ...) with
an error by the delta method (blocking of the linearised series, so correlations between
the series and in time are included).
"""

import math

import attrs
import numpy as np

MIN_BLOCKS = 8       # blocking levels with fewer blocks are not used
MIN_SAMPLES = 16     # below this, blocking is not attempted (naive error, converged=False)
MSER_BATCH = 5       # the batch size of MSER-5
TREND_Z = 4.0        # drift between the tail's halves, in standard errors, called a trend
TREND_MIN = 2 * MIN_SAMPLES   # shorter tails are not tested for a trend


@attrs.frozen
class Estimate:
    """A mean (or a function of means) with its one-sigma standard error.

    Attributes
    ----------
    value, error : float or numpy.ndarray
        The mean and its standard error (arrays of equal shape for profiles).
    n_samples : int
        Samples used after the cut.
    cut : int
        Samples dropped at the start.
    n_effective : float
        Number of effectively independent samples, var(x) / error^2 (nan for derived
        quantities, where it is undefined).
    converged : bool
        False if the blocking found no plateau (the error is then a lower bound) or
        the series was too short for blocking.
    trending : bool
        True if the series still drifts after the cut (``trend``): there is then no
        steady value, and the error bar means nothing.
    """

    value: object
    error: object
    n_samples: int = 0
    cut: int = 0
    n_effective: float = math.nan
    converged: bool = True
    trending: bool = False

    @property
    def trusted(self):
        """True if the error bar is an estimate of the standard error: the blocking
        converged and the series does not trend."""
        return bool(self.converged) and not bool(self.trending)

    def to_hdf5(self, group, name, units, **attributes):
        """Write this estimate as the dataset ``name`` of the h5py ``group``: the value,
        with attributes ``error``, ``units``, ``n_samples``, ``cut``, ``n_effective``,
        ``converged``, ``trending`` and any further ``attributes`` (a result in the run
        file, docs/format.md). ``from_hdf5`` reads it back."""
        ds = group.create_dataset(name, data=np.asarray(self.value, dtype=float))
        ds.attrs.update({"error": np.asarray(self.error, dtype=float), "units": units,
                         **attributes, "n_samples": int(self.n_samples),
                         "cut": int(self.cut), "n_effective": float(self.n_effective),
                         "converged": bool(self.converged),
                         "trending": bool(np.any(self.trending))})
        return ds

    @classmethod
    def from_hdf5(cls, ds):
        """The Estimate ``to_hdf5`` wrote to the h5py dataset ``ds`` (files without
        ``trending`` read as not trending)."""
        value, error = ds[()], ds.attrs["error"]
        return cls(float(value) if np.ndim(value) == 0 else np.asarray(value),
                   float(error) if np.ndim(error) == 0 else np.asarray(error),
                   int(ds.attrs["n_samples"]), int(ds.attrs["cut"]),
                   float(ds.attrs["n_effective"]), bool(ds.attrs["converged"]),
                   bool(ds.attrs.get("trending", False)))

    def __str__(self):
        if np.ndim(self.value) == 0:
            flag = " (trending)" if self.trending else ""
            return f"{self.value:.6g} +- {self.error:.2g}{flag}"
        return f"{np.asarray(self.value)!r} +- {np.asarray(self.error)!r}"


@attrs.frozen
class Blocking:
    """The full Flyvbjerg-Petersen table of ``blocking(x)``.

    n_blocks[k], variance[k] (sigma_k^2, the variance-of-the-mean estimate of level k),
    variance_error[k] (its error, sigma_k^2 sqrt(2 / (n_k - 1))), level (the chosen
    plateau level), mean, stderr, converged.
    """

    mean: float
    stderr: float
    level: int
    converged: bool
    n_blocks: np.ndarray
    variance: np.ndarray
    variance_error: np.ndarray


def _as_series(x):
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"a time series must be one-dimensional, got shape {x.shape}")
    return x


def steady_state_start(x, batch=MSER_BATCH):
    """Index of the first steady-state sample of ``x`` by MSER (module docstring).

    Series with fewer than 4 batches return 0 (nothing can be told apart); a series
    with fewer than 4 * ``batch`` samples is analysed with batch 1. Non-finite samples
    make the answer 0.

    Parameters
    ----------
    x : array_like
        1D series.
    batch : int
        Samples per MSER batch.

    Returns
    -------
    int
        Number of leading samples to drop.
    """
    x = _as_series(x)
    n = len(x)
    if batch < 1:
        raise ValueError(f"batch must be >= 1, got {batch}")
    if n < 4 * batch:
        batch = 1
    m = n // batch
    if m < 4 or not np.all(np.isfinite(x)):
        return 0
    z = x[: m * batch].reshape(m, batch).mean(axis=1)
    # suffix sums give every truncation's mean and sum of squares in O(m)
    s1 = np.cumsum(z[::-1])[::-1]
    s2 = np.cumsum((z * z)[::-1])[::-1]
    d = np.arange(0, m // 2 + 1)
    k = m - d
    ss = s2[d] - s1[d] ** 2 / k
    mser = np.maximum(ss, 0.0) / k ** 2
    return int(d[np.argmin(mser)]) * batch


def trend(x):
    """Whether a steady-state tail ``x`` still drifts (module docstring, item 3).

    Parameters
    ----------
    x : array_like
        1D series after the cut.

    Returns
    -------
    z : float
        |m_2 - m_1| / sqrt(e_1^2 + e_2^2) between the means of the two halves (nan
        for tails shorter than ``TREND_MIN`` samples, or constant ones).
    trending : bool
        z > ``TREND_Z`` (False where z is nan: nothing can be told).
    """
    x = _as_series(x)
    n = len(x)
    if n < TREND_MIN or not np.all(np.isfinite(x)):
        return math.nan, False
    h = n // 2
    m1, e1 = block_error(x[:h])
    m2, e2 = block_error(x[n - h:])
    scale = math.hypot(e1, e2)
    if not scale > 0.0:
        return (0.0, False) if m1 == m2 else (math.inf, True)
    z = abs(m2 - m1) / scale
    return z, bool(z > TREND_Z)


def blocking(x):
    """Flyvbjerg-Petersen blocking of ``x`` with the plateau criterion of Lee et al.

    Parameters
    ----------
    x : array_like
        1D correlated series.

    Returns
    -------
    Blocking
        The whole table; see the module docstring.
    """
    x = _as_series(x)
    n = len(x)
    nan = math.nan
    if n == 0:
        return Blocking(nan, nan, 0, False, np.zeros(0), np.zeros(0), np.zeros(0))
    mean = float(np.mean(x))
    if n == 1 or not np.all(np.isfinite(x)):
        return Blocking(mean, nan, 0, False, np.array([n]), np.array([nan]),
                        np.array([nan]))
    if n < MIN_SAMPLES:
        var = float(np.var(x, ddof=1)) / n
        return Blocking(mean, math.sqrt(var), 0, False, np.array([n]), np.array([var]),
                        np.array([var * math.sqrt(2.0 / (n - 1))]))
    nb, var = [], []
    y = x
    while len(y) >= MIN_BLOCKS:
        k = len(y)
        dev = y - y.mean()
        s2 = float(np.mean(dev * dev))
        nb.append(k)
        var.append(s2 / (k - 1))
        y = y[: 2 * (k // 2)]
        y = 0.5 * (y[0::2] + y[1::2])
    nb = np.array(nb)
    var = np.array(var)
    levels = len(nb)
    level, converged = levels - 1, False
    if var[0] == 0:
        level, converged = 0, True          # a constant series: the error is exactly 0
    else:
        size = 2.0 ** np.arange(levels)
        ok = size ** 3 > 2.0 * n * (var / var[0]) ** 2
        if np.any(ok):
            level, converged = int(np.argmax(ok)), True
    err = var * np.sqrt(2.0 / (nb - 1))
    return Blocking(mean, math.sqrt(var[level]), level, converged, nb, var, err)


def block_error(x):
    """Mean and standard error of the mean of a correlated series, by blocking.

    Short series are handled without failing: no sample gives (nan, nan), one sample
    (x, nan), fewer than ``MIN_SAMPLES`` the naive std / sqrt(n) (see ``blocking`` for
    whether a plateau was found).

    Parameters
    ----------
    x : array_like
        1D series.

    Returns
    -------
    mean, error : float
    """
    b = blocking(x)
    return b.mean, b.stderr


def resolve_cut(cut, *series):
    """The number of leading samples to drop: ``cut`` if an integer, else (``"auto"``)
    the largest MSER cut among ``series``, so that every series is cut the same."""
    if isinstance(cut, str):
        if cut != "auto":
            raise ValueError(f"cut must be 'auto' or an integer, got {cut!r}")
        return max([steady_state_start(s) for s in series] or [0])
    if isinstance(cut, bool) or not isinstance(cut, (int, np.integer)) or cut < 0:
        raise ValueError(f"cut must be 'auto' or an integer >= 0, got {cut!r}")
    return int(cut)


def mean_with_error(x, cut="auto"):
    """Steady-state mean of ``x`` with its blocking standard error.

    Parameters
    ----------
    x : array_like
        1D series.
    cut : "auto" or int
        "auto" (MSER, ``steady_state_start``) or the number of leading samples to
        drop.

    Returns
    -------
    Estimate
    """
    x = _as_series(x)
    c = min(resolve_cut(cut, x), len(x))
    tail = x[c:]
    b = blocking(tail)
    n = len(tail)
    neff = math.nan
    if n > 1 and b.stderr > 0 and np.isfinite(b.stderr):
        neff = float(np.var(tail, ddof=1)) / b.stderr ** 2
    elif n > 1 and b.stderr == 0:
        neff = float(n)
    return Estimate(b.mean, b.stderr, n, c, neff, b.converged, trend(tail)[1])


def _call(f, args):
    """float(f(*args)); nan where f is undefined (a math domain error, 0 / 0, ...)."""
    with np.errstate(all="ignore"):
        try:
            return float(f(*args))
        except (ValueError, ZeroDivisionError, OverflowError):
            return math.nan


def function_of_means(f, series, cut="auto", step=1e-6):
    r"""f(<x_1>, ..., <x_k>) with a standard error by the delta method.

    ``series``: a sequence of k equally long 1D arrays sampled at the same times (for
    example a per-interval numerator and a per-snapshot denominator). The error is the
    blocking standard error of the linearised series

    .. math:: \ell_t = \sum_a \frac{\partial f}{\partial \mu_a} (x_{a,t} - \mu_a),

    which carries the cross-correlations of the series and their correlation in time.
    The gradient is taken by central differences with relative ``step``. The same cut
    (the largest MSER cut among the series if "auto") is applied to every series.
    A non-finite value gives a nan error.

    Parameters
    ----------
    f : callable
        f(mu_1, ..., mu_k) -> float.
    series : sequence of array_like
        k equally long 1D series.
    cut : "auto" or int
        As in ``mean_with_error``.
    step : float
        Relative step of the central differences.

    Returns
    -------
    Estimate
        n_effective is nan.
    """
    cols = [_as_series(s) for s in series]
    if not cols:
        raise ValueError("function_of_means needs at least one series")
    n = len(cols[0])
    if any(len(c) != n for c in cols):
        raise ValueError(f"series lengths differ: {[len(c) for c in cols]}")
    c = min(resolve_cut(cut, *cols), n)
    x = np.column_stack([col[c:] for col in cols]) if n - c else np.zeros((0, len(cols)))
    nt = len(x)
    if nt == 0:
        return Estimate(math.nan, math.nan, 0, c, math.nan, False)
    mu = x.mean(axis=0)
    value = _call(f, mu)
    if not np.isfinite(value) or not np.all(np.isfinite(x)):
        return Estimate(value, math.nan, nt, c, math.nan, False)
    scale = np.abs(mu) + x.std(axis=0)
    grad = np.zeros(len(cols))
    for a in range(len(cols)):
        h = step * scale[a]
        if h == 0:
            continue
        up, dn = mu.copy(), mu.copy()
        up[a] += h
        dn[a] -= h
        grad[a] = (_call(f, up) - _call(f, dn)) / (2.0 * h)
    if not np.all(np.isfinite(grad)):
        return Estimate(value, math.nan, nt, c, math.nan, False)
    lin = (x - mu) @ grad
    b = blocking(lin)
    return Estimate(value, b.stderr, nt, c, math.nan, b.converged, trend(lin)[1])
