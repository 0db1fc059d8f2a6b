"""Power-law fits of the order parameter (paper eqs. 3.2-3.5).

    S = A (L/D)^alpha          (3.2)    over aspect ratios at fixed phi and e_n
    S = B (1 - e_n^2)^beta     (3.4)    over restitutions at fixed phi and L/D

fitted by least squares (``scipy.optimize.curve_fit``; weighted if standard errors
``sigma`` of S are given), with the paper's deviation measure

    E = sqrt( sum (S - fit)^2 / sum S )        (E_LD, eq. 3.3; E_en, eq. 3.5).
"""

import math

import attrs
import numpy as np
from scipy.optimize import curve_fit


@attrs.frozen(eq=False)
class PowerLawFit:
    """y = prefactor x^exponent: parameters with their standard errors (from the fit
    covariance; scaled by the residuals unless ``sigma`` was given as absolute), the
    paper's deviation E, and the data."""

    prefactor: float
    exponent: float
    prefactor_error: float
    exponent_error: float
    deviation: float
    x: np.ndarray
    y: np.ndarray

    def __call__(self, x):
        return self.prefactor * np.asarray(x, dtype=float) ** self.exponent


def power_law(x, prefactor, exponent):
    return prefactor * np.power(x, exponent)


def deviation(x, y, prefactor, exponent):
    """The paper's E = sqrt(sum (y - prefactor x^exponent)^2 / sum y) (eqs. 3.3, 3.5)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    return math.sqrt(float(np.sum((y - power_law(x, prefactor, exponent)) ** 2))
                     / float(np.sum(y)))


def fit_power_law(x, y, sigma=None, absolute_sigma=True):
    """Least-squares y = A x^alpha over x > 0 (at least 2 points; 3 for errors)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or len(x) < 2:
        raise ValueError("x and y must be 1D arrays of equal length >= 2")
    if np.any(x <= 0):
        raise ValueError("a power law needs x > 0 (L/D > 0, e_n < 1)")
    if np.all(y > 0):
        slope, icpt = np.polyfit(np.log(x), np.log(y), 1)   # initial guess, log-log
        p0 = (math.exp(icpt), slope)
    else:
        p0 = (float(np.mean(y)), 1.0)
    if sigma is not None:
        sigma = np.asarray(sigma, dtype=float)
    popt, pcov = curve_fit(power_law, x, y, p0=p0, sigma=sigma,
                           absolute_sigma=absolute_sigma and sigma is not None,
                           maxfev=10000)
    with np.errstate(invalid="ignore"):
        perr = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else (math.nan,) * 2
    a, alpha = (float(v) for v in popt)
    return PowerLawFit(a, alpha, float(perr[0]), float(perr[1]),
                       deviation(x, y, a, alpha), x, y)


def fit_aspect(aspects, order, sigma=None):
    """S = A (L/D)^alpha (eq. 3.2); ``deviation`` is E_LD (eq. 3.3)."""
    return fit_power_law(aspects, order, sigma)


def fit_restitution(restitutions, order, sigma=None):
    """S = B (1 - e_n^2)^beta (eq. 3.4) over e_n < 1; ``deviation`` is E_en (eq. 3.5)."""
    e = np.asarray(restitutions, dtype=float)
    return fit_power_law(1.0 - e * e, order, sigma)
