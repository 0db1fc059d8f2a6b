"""``Results``: what a run measured, by name, each with its standard error.

Every observable names its results: a built-in one lists the scalar results it
publishes (``Observable.published``: ``res["S"]``, ``granflow summary``, target errors,
the ``/results`` group of the HDF5 file), under the same key its ``result()`` uses;
``Results.observables`` holds every result of every observable. The scalar results of
an observable that does not declare them (a plugin's, a user's) are published under
their own key when it is the observable's name (``res["abs_vy"]`` for an observable
named "abs_vy" with a result "abs_vy"), else as "<observable name>.<key>"
(``publish``); they can be a target error as well. Sign conventions
(docs/conventions.md): ``sxx``, ``syy`` are the diagonal components of the pressure
tensor P (positive in compression, as the paper's sigma_xx with p = (sigma_xx +
sigma_yy) / 2); ``sxy = -P_xy`` and ``syx = -P_yx`` are the shear stresses with the
paper's sign (positive for a positive shear rate).

Units: D = m = 1, time tau = 1 / shear rate (see ``granflow.observables.base``); each
result's units are in ``Results.units``.
"""

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from .errors import GranflowError, ParameterError
from .observables import BUILTIN, collect

#: run counters reported next to the estimates (exact numbers, no error)
INFO_KEYS = ("collisions", "strain", "wall_s")
#: the order of the built-in results (``granflow.observables.paper``'s), for files
ORDER = tuple(key for cls in BUILTIN.values() for key in (cls.published or {}))


def _publishes(observable):
    return observable.published is not None


def publish(observable, key):
    """Public name of the result ``key`` of an observable named ``observable`` that
    does not declare what it publishes (``Observable.published`` None)."""
    return key if key == observable else f"{observable}.{key}"


def locate(name, observables):
    """(observable name, result key, description) of the public ``name`` among
    ``observables``: a key one of them publishes, else "<observable>[.<key>]"."""
    for o in observables:
        if _publishes(o) and name in o.published:
            return o.name, name, o.published[name]
    observable, dot, key = name.partition(".")
    return observable, key if dot else name, ""


def names_of(observables, scene=None):
    """The public names ``observables`` publish, for messages: every key they declare
    (with those they add in ``scene``, ``Observable.species_results``), and
    "<name>[.<key>]" for each observable that does not declare its keys."""
    return ([key for o in observables if _publishes(o) for key in _declared(o, scene)]
            + [f"{o.name}[.<key>]" for o in observables if not _publishes(o)])


def measurable(name, observables, scene=None):
    """Whether ``observables`` (a list) publish the result ``name``: a key one of them
    declares (or adds in ``scene``, such as a mixture's ``T[1]``), or "<name>" /
    "<name>.<key>" of one that does not declare its keys (known only once it has
    results)."""
    if any(_publishes(o) and name in _declared(o, scene) for o in observables):
        return True
    observable = name.partition(".")[0]
    return any(o.name == observable and not _publishes(o) for o in observables)


def _declared(observable, scene):
    """The keys ``observable`` declares: ``published``, and in ``scene`` its
    ``species_results``."""
    keys = dict(observable.published)
    if scene is not None:
        keys.update(observable.species_results(scene))
    return keys


def check_names(observables):
    """ParameterError unless the observables have distinct names and publish distinct
    results."""
    names = [o.name for o in observables]
    if len(set(names)) != len(names):
        raise ParameterError(f"observables must have distinct names, got {names}")
    seen = {}
    for o in observables:
        keys = list(o.published) if _publishes(o) else [o.name]
        for key in keys:
            if key in seen:
                raise ParameterError(
                    f"observables {seen[key]!r} and {o.name!r} both publish a result "
                    f"{key!r}: rename one of them")
            seen[key] = o.name


class Results(Mapping):
    """Read-only mapping public name (module docstring) -> ``statistics.Estimate``.

    Attributes: ``units`` (name -> units string), ``info`` (run counters: at least
    ``collisions`` during the measurement, measured ``strain``, ``wall_s`` wall-clock
    seconds of the whole run, plus how equilibration and stopping went),
    ``observables`` (observable name -> its full ``result()`` dict, profiles included),
    ``histograms`` (observable name -> key -> ``Histogram``), ``path`` (the HDF5
    file the results belong to, or None), and what was measured: ``scene`` (the
    ``Scene``), ``n_bodies``, ``area_fraction`` and ``seed`` (each None where unknown).
    """

    __slots__ = ("_estimates", "units", "info", "observables", "histograms", "path",
                 "scene", "n_bodies", "area_fraction", "seed")

    def __init__(self, estimates, units, info, observables=None, histograms=None,
                 path=None, scene=None, n_bodies=None, area_fraction=None, seed=None):
        def freeze(d):
            return MappingProxyType(dict(d or {}))

        for name, value in (("_estimates", freeze(estimates)), ("units", freeze(units)),
                            ("info", freeze(info)),
                            ("observables", freeze({k: freeze(v) for k, v in
                                                    (observables or {}).items()})),
                            ("histograms", freeze({k: freeze(v) for k, v in
                                                   (histograms or {}).items()})),
                            ("path", None if path is None else str(path)),
                            ("scene", scene),
                            ("n_bodies", None if n_bodies is None else int(n_bodies)),
                            ("area_fraction", None if area_fraction is None
                             else float(area_fraction)),
                            ("seed", None if seed is None else int(seed))):
            object.__setattr__(self, name, value)

    @classmethod
    def from_observables(cls, observables, info, cut="auto", path=None, **measured):
        """Results of started ``observables`` with one common steady-state cut (the
        largest MSER cut of all, as ``granflow.observables.collect``); ``measured``:
        ``scene``, ``n_bodies``, ``area_fraction``, ``seed``."""
        sampled = [o for o in observables if o.n_samples > 0]
        if isinstance(cut, str):
            cut = max([o.resolve_cut(cut) for o in sampled] or [0])
        raw = collect(sampled, cut)
        estimates, units = {}, {}
        for o in sampled:
            if _publishes(o):
                names = {key: key for key in o.published if key in raw[o.name]}
            else:
                names = {key: publish(o.name, key) for key, est in raw[o.name].items()
                         if np.ndim(est.value) == 0}
            for key, name in names.items():
                estimates[name] = raw[o.name][key]
                units[name] = o.unit(key)
        hists = {o.name: o.histograms(cut) for o in sampled}
        return cls(estimates, units, {**info, "cut": int(cut)}, raw,
                   {k: v for k, v in hists.items() if v}, path, **measured)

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
