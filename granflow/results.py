"""``Results``: what a run measured, by name, each with its standard error.

``NAMES`` is the one table that maps the short public names (``sim.results["S"]``,
``granflow summary``, the ``/results`` group of the HDF5 file) onto the built-in
observables' own result keys. The scalar results of any other observable (a plugin's,
a user's) are published under their own key when it is the observable's name
(``res["abs_vy"]`` for an observable named "abs_vy" with a result "abs_vy"), else as
"<observable name>.<key>" (``publish``); they can be a target error as well. Sign conventions (docs/conventions.md): ``sxx``, ``syy`` are the
diagonal components of the pressure tensor P (positive in compression, as the paper's
sigma_xx with p = (sigma_xx + sigma_yy) / 2); ``sxy = -P_xy`` and ``syx = -P_yx`` are
the shear stresses with the paper's sign (positive for a positive shear rate).

Units: D = m = 1, time tau = 1 / shear rate (see ``granflow.observables.base``); each
result's units are in ``Results.units``.
"""

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from .errors import GranflowError
from .observables import collect

#: public name -> (observable name, its result key, description)
NAMES = {
    "S": ("order", "S", "orientational order parameter (largest eigenvalue of <Q>)"),
    "theta_p": ("order", "theta_p", "angle of the director (eigenvector of <Q>)"),
    "Q_xx": ("order", "Q_xx", "order tensor <cos 2 theta>"),
    "Q_xy": ("order", "Q_xy", "order tensor <sin 2 theta>"),
    "T": ("temperature", "T", "granular temperature (T_x + T_y + T_w) / 3"),
    "Tx": ("temperature", "T_x", "m <v'_x^2>"),
    "Ty": ("temperature", "T_y", "m <v'_y^2>"),
    "Tw": ("temperature", "T_w", "I <omega'^2>"),
    "Tx_over_T": ("temperature", "T_x_over_T", "T_x / T"),
    "Ty_over_T": ("temperature", "T_y_over_T", "T_y / T"),
    "Tw_over_T": ("temperature", "T_w_over_T", "T_w / T"),
    "nu": ("collision_frequency", "nu", "collisions per body per unit time"),
    "p": ("stress", "p", "pressure (P_xx + P_yy) / 2"),
    "sxx": ("stress", "P_xx", "normal stress P_xx (kinetic + collisional)"),
    "syy": ("stress", "P_yy", "normal stress P_yy (kinetic + collisional)"),
    "sxy": ("stress", "s_xy", "shear stress -P_xy"),
    "syx": ("stress", "s_yx", "shear stress -P_yx"),
    "shear_stress": ("stress", "shear_stress", "(sxy + syx) / 2"),
    "sxy_over_p": ("stress", "shear_stress_over_p", "(sxy + syx) / (2 p)"),
    "N1_over_p": ("stress", "normal_stress_difference", "(sxx - syy) / p"),
    "antisymmetry": ("stress", "antisymmetry", "2 (sxy - syx) / (sxy + syx)"),
    "omega_mean": ("angular_velocity", "omega", "mean angular velocity (ccw positive)"),
    "omega_scaled": ("angular_velocity", "omega_scaled", "<omega> / (-shear_rate / 2)"),
    "dissipation": ("dissipation", "Gamma", "energy lost in collisions per area and time"),
    "shear_work": ("energy_balance", "shear_work", "-shear_rate (P^k_xy + P^c_yx)"),
    "energy_balance": ("energy_balance", "ratio", "shear work / dissipation (1 if steady)"),
    "skewness_vx": ("velocity_distribution", "skewness_x", "skewness of v'_x"),
    "skewness_vy": ("velocity_distribution", "skewness_y", "skewness of v'_y"),
    "skewness_w": ("velocity_distribution", "skewness_w", "skewness of omega'"),
    "kurtosis_vx": ("velocity_distribution", "kurtosis_x", "excess kurtosis of v'_x"),
    "kurtosis_vy": ("velocity_distribution", "kurtosis_y", "excess kurtosis of v'_y"),
    "kurtosis_w": ("velocity_distribution", "kurtosis_w", "excess kurtosis of omega'"),
    "T_phi2_1me2": ("ratios", "T_phi2_1me2", "T phi^2 (1 - e^2)"),
    "nu_over_phi_sqrtT": ("ratios", "nu_over_phi_sqrtT", "nu / (phi sqrt T)"),
    "p_over_T": ("ratios", "p_over_T", "p / T"),
    "p_over_nu_sqrtT": ("ratios", "p_over_nu_sqrtT", "p / (nu sqrt T)"),
    "sxy_over_p_sqrt_1me2": ("ratios", "s_xy_over_p_sqrt_1me2", "sxy / (p sqrt(1 - e^2))"),
    "D_prime": ("ratios", "D_prime", "sxy gamma / ((1 - e^2) phi^2 T^1.5)"),
    "D_double_prime": ("ratios", "D_double_prime", "sxy gamma / ((1 - e^2) phi nu T)"),
}

#: run counters reported next to the estimates (exact numbers, no error)
INFO_KEYS = ("collisions", "strain", "wall_s")
#: the observables whose results ``NAMES`` names
BUILTIN_OBSERVABLES = frozenset(obs for obs, _, _ in NAMES.values())


def publish(observable, key):
    """Public name of result ``key`` of an observable named ``observable`` that is not
    in ``NAMES``."""
    return key if key == observable else f"{observable}.{key}"


def locate(name):
    """(observable name, result key, description) of the public ``name``."""
    if name in NAMES:
        return NAMES[name]
    observable, dot, key = name.partition(".")
    return (observable, key if dot else name, "")


def names_of(observables):
    """The public names ``observables`` publish, for messages: every ``NAMES`` entry
    of theirs, and "<name>[.<key>]" for each other observable."""
    have = {o.name for o in observables}
    return ([n for n, (obs, _, _) in NAMES.items() if obs in have]
            + [f"{o.name}[.<key>]" for o in observables
               if o.name not in BUILTIN_OBSERVABLES])


def measurable(name, observables):
    """Whether ``observables`` (a list) publish the result ``name``: a ``NAMES`` entry
    whose observable is there, or "<name>" / "<name>.<key>" of another one there (its
    keys are known only once it has results)."""
    have = {o.name for o in observables}
    if name in NAMES:
        return NAMES[name][0] in have
    observable = name.partition(".")[0]
    return observable in have and observable not in BUILTIN_OBSERVABLES


class Results(Mapping):
    """Read-only mapping public name (``NAMES``) -> ``statistics.Estimate``.

    Attributes: ``units`` (name -> units string), ``info`` (run counters: at least
    ``collisions`` during the measurement, measured ``strain``, ``wall_s`` wall-clock
    seconds of the whole run, plus how equilibration and stopping went),
    ``observables`` (observable name -> its full ``result()`` dict, profiles included),
    ``histograms`` (observable name -> key -> ``Histogram``) and ``path`` (the HDF5
    file the results belong to, or None).
    """

    __slots__ = ("_estimates", "units", "info", "observables", "histograms", "path")

    def __init__(self, estimates, units, info, observables=None, histograms=None,
                 path=None):
        def freeze(d):
            return MappingProxyType(dict(d or {}))

        for name, value in (("_estimates", freeze(estimates)), ("units", freeze(units)),
                            ("info", freeze(info)),
                            ("observables", freeze({k: freeze(v) for k, v in
                                                    (observables or {}).items()})),
                            ("histograms", freeze({k: freeze(v) for k, v in
                                                   (histograms or {}).items()})),
                            ("path", None if path is None else str(path))):
            object.__setattr__(self, name, value)

    @classmethod
    def from_observables(cls, observables, info, cut="auto", path=None):
        """Results of started ``observables`` with one common steady-state cut (the
        largest MSER cut of all, as ``granflow.observables.collect``)."""
        sampled = [o for o in observables if o.n_samples > 0]
        if isinstance(cut, str):
            cut = max([o.resolve_cut(cut) for o in sampled] or [0])
        raw = collect(sampled, cut)
        by_name = {o.name: o for o in sampled}
        estimates, units = {}, {}
        for name, (obs, key, _) in NAMES.items():
            if obs in raw and key in raw[obs]:
                estimates[name] = raw[obs][key]
                units[name] = by_name[obs].unit(key)
        for obs in raw:
            if obs in BUILTIN_OBSERVABLES:
                continue
            for key, est in raw[obs].items():
                if np.ndim(est.value) == 0:
                    estimates[publish(obs, key)] = est
                    units[publish(obs, key)] = by_name[obs].unit(key)
        hists = {o.name: o.histograms(cut) for o in sampled}
        return cls(estimates, units, {**info, "cut": int(cut)}, raw,
                   {k: v for k, v in hists.items() if v}, path)

    def __setattr__(self, name, value):
        raise AttributeError("Results are read-only")

    def __getitem__(self, name):
        try:
            return self._estimates[name]
        except KeyError:
            raise KeyError(f"no result {name!r}; available: {sorted(self._estimates)}"
                           ) from None

    def __iter__(self):
        return iter(self._estimates)

    def __len__(self):
        return len(self._estimates)

    def __repr__(self):
        return f"<Results: {len(self)} estimates, {self.info.get('strain', 0):g} strain>"

    @property
    def profiles(self):
        """The ``Profiles`` results (key -> Estimate with arrays over the slabs; ``y``
        the slab centres), or {} if the run had no profiles."""
        return self.observables.get("profiles", {})

    def summary(self):
        """Flat dict: every result ``name`` -> value and ``name_err`` -> standard error
        (floats, nan where undefined), plus the run counters of ``info``."""
        out = {}
        for name, est in self._estimates.items():
            out[name] = float(est.value)
            out[f"{name}_err"] = float(est.error)
        for key, value in self.info.items():
            out[key] = value
        return out

    def to_frame(self):
        """A pandas DataFrame, one row per result (value, error, units, n_samples,
        cut, n_effective, converged, trending). Needs pandas (``pip install pandas``)."""
        try:
            import pandas as pd
        except ImportError:
            raise GranflowError("Results.to_frame needs pandas: pip install pandas "
                                "(or use Results.summary(), a plain dict)") from None
        rows = {name: {"value": float(e.value), "error": float(e.error),
                       "units": self.units.get(name, "1"), "n_samples": e.n_samples,
                       "cut": e.cut, "n_effective": e.n_effective,
                       "converged": e.converged, "trending": e.trending}
                for name, e in self._estimates.items()}
        return pd.DataFrame.from_dict(rows, orient="index")

    def table(self):
        """A readable text table of every result with its error and units, then the
        run counters."""
        lines = [f"{'result':<22} {'value':>13} {'error':>11}  units"]
        for name, e in self._estimates.items():
            if e.trending:
                flag = "  (still drifting: no steady value)"
            elif not e.converged and math.isfinite(e.error):
                flag = "  (error is a lower bound)"
            else:
                flag = ""
            lines.append(f"{name:<22} {_num(e.value):>13} {_num(e.error):>11}  "
                         f"{self.units.get(name, '1')}{flag}")
        lines.append("")
        for key, value in self.info.items():
            text = f"{value:.6g}" if isinstance(value, float) else value
            lines.append(f"{key:<22} {text}")
        return "\n".join(lines)


def _num(x):
    x = float(np.asarray(x))
    return "nan" if math.isnan(x) else f"{x:.6g}"
