"""The abstract ``Observable``: one measured quantity of a run.

Sampling protocol (what a driver such as ``Simulation.run`` or ``observe`` does):

1. ``start(scene, state)`` with the synchronised state at the beginning of the
   measurement (after equilibration). It resets everything; it takes no sample.
2. For each interval k = 1, 2, ... of equal length ``duration``:
   ``collisions(log, duration)`` with the ``CollisionLog`` of that interval (only if
   ``needs`` is "log" or "both"), then ``sample(state)`` with the synchronised state
   at its end (only if ``needs`` is "snapshots" or "both"), in this order. A
   ``collisions`` or ``sample`` with a keyword parameter ``shared`` also gets the
   ``shared.Shared`` of that log or state (optional; ``driver``).

To continue an interrupted run, ``state_dict()`` gives the accumulators as numpy arrays
and ``restore(scene, data)`` (on a fresh observable with the same parameters) puts them
back; the continuation is bit for bit that of the original.

So sample k of every series refers to interval k: snapshot values are taken at its
end, log values are its totals divided by its length. All series of all observables of
a run have the same length and the same times, and a cut (an integer number of leading
samples) means the same thing for all of them.

``series()`` gives the per-sample time series (1D arrays; ``Profiles`` gives 2D
arrays, samples x slabs); ``result(cut)`` reduces them to ``Estimate``s (value and
standard error, ``granflow.statistics``), after the steady-state cut: "auto" takes the
largest MSER cut among the observable's series. ``to_hdf5(group)`` writes both, with
units as attributes.

Units (``UNITS``): lengths in disk diameters D, masses in body masses m, times in tau
(the inverse shear rate, or whatever time unit the run uses). Stresses are 2D (force
per length): m / tau^2. Pressure tensors are positive in compression
(docs/conventions.md).
"""

import abc
import math
from collections import defaultdict
from typing import ClassVar, Mapping

import attrs
import numpy as np

from .. import statistics
from ..state import ARRAYS as STATE_ARRAYS, FIELDS as STATE_FIELDS, State

NEEDS = ("snapshots", "log", "both")

DIMENSIONLESS = "1"
TEMPERATURE = "m D^2 / tau^2"
STRESS = "m / tau^2"
RATE = "1 / tau"
DISSIPATION = "m / tau^3"
ANGLE = "rad"
ANGULAR_VELOCITY = "rad / tau"
VELOCITY = "D / tau"
LENGTH = "D"
TIME = "tau"


@attrs.define(eq=False, slots=False)
class Observable(abc.ABC):
    """Base class of every observable (subclasses are attrs classes; their attrs fields
    are their parameters, and ``to_dict`` serialises them).

    Subclasses implement ``sample`` and/or ``collisions`` (recording with
    ``_record``), and ``result``. The protocol is in the module docstring and in
    docs/observables.md.

    Attributes
    ----------
    name : str
        Class attribute: the key under which a run stores it.
    needs : str
        Class attribute: "snapshots", "log" or "both": what the driver feeds it.
    units : dict
        Class attribute: series and result keys -> units string.
    published : dict or None
        Class attribute: the scalar results that ``Results`` shows under their own key
        (``res["T"]``, ``granflow summary``, target errors), key -> one-line
        description, in display order; the other keys stay in
        ``Results.observables``. None (the default): every scalar result is published,
        as ``key`` if it equals ``name``, else as ``"<name>.<key>"``
        (``granflow.results``).
    """

    component_kind = "observable"  # what granflow.registry files it under

    name: ClassVar[str] = "observable"
    needs: ClassVar[str] = "snapshots"
    units: ClassVar[Mapping[str, str]] = {}
    published: ClassVar[Mapping[str, str] | None] = None
    #: series keys of older run files -> today's (``restore`` reads them)
    renamed_series: ClassVar[Mapping[str, str]] = {}

    # -- protocol ---------------------------------------------------------------------
    def start(self, scene, state):
        """Reset and remember the scene and the starting state (no sample is taken).

        Parameters
        ----------
        scene : Scene
        state : State
            Synchronised, at the start of the measurement.
        """
        if self.needs not in NEEDS:
            raise ValueError(f"{type(self).__name__}.needs must be one of {NEEDS}")
        self.scene = scene
        self.n = state.n
        self.box = np.array(state.box, dtype=float)
        self.area = float(self.box[0] * self.box[1])
        self.start_time = float(state.time)
        self.last_state = state
        self._series = defaultdict(list)
        self._series_arrays = None
        self._histograms = defaultdict(list)
        self._times = []
        self._durations = []

    def species_results(self, scene):
        """The results published in ``scene`` beyond the class's ``published``: a
        mixture's per-species results (key -> description, e.g. ``"T[1]"``); {} by
        default. Known before the run starts, so a target error may name them."""
        return {}

    def sample(self, state):
        """Record what a synchronised snapshot at the end of an interval shows.

        Parameters
        ----------
        state : State
            At the end of the interval.
        """
        self._check_started()
        self._times.append(float(state.time))
        self.last_state = state

    def collisions(self, log, duration):
        """Record what the collision log of one interval shows.

        Parameters
        ----------
        log : CollisionLog
            Every collision of the interval.
        duration : float
            Length of the interval, > 0.
        """
        self._check_started()
        if not duration > 0:
            raise ValueError(f"duration must be > 0, got {duration!r}")
        self._durations.append(float(duration))

    def result(self, cut="auto"):
        """The steady-state results.

        By default the mean and block error of every series; observables with derived
        quantities extend it.

        Parameters
        ----------
        cut : "auto" or int
            Leading samples to drop ("auto": the largest MSER cut among the series).

        Returns
        -------
        dict
            Result key -> ``statistics.Estimate``.
        """
        self._check_samples()
        return self._means(cut)

    def histograms(self, cut="auto"):
        """dict name -> ``Histogram`` (empty for observables without distributions)."""
        return {}

    def derived_series(self, cut="auto"):
        """dict key -> per-sample series computed from the recorded ones with the
        steady-state ``cut`` (written to the run file beside them; {} by default)."""
        return {}

    def applies_to(self, scene):
        """Whether this observable means something for ``scene`` (default True; the
        order parameter and the mean spin need bodies with an orientation)."""
        return True

    # -- checkpoint -------------------------------------------------------------------
    def state_dict(self):
        """The accumulators as a flat dict name -> numpy array ({} before ``start``).

        Keys: ``n``, ``box``, ``start_time``, ``times``, ``durations``,
        ``series/<key>`` (samples first), ``histograms/<key>`` (samples x bins) and
        ``last_state/<field>`` (the last synchronised state seen, which log
        observables replay collisions from). Values are stored exactly (float64), so
        ``restore`` continues bit for bit.
        """
        if not self.started:
            return {}
        data = {"n": np.array(self.n), "box": self.box.copy(),
                "start_time": np.array(self.start_time),
                "times": np.asarray(self._times, dtype=float),
                "durations": np.asarray(self._durations, dtype=float)}
        for key, values in self._series.items():
            data[f"series/{key}"] = np.asarray(values, dtype=float)
        for key, values in self._histograms.items():
            data[f"histograms/{key}"] = np.asarray(values, dtype=float)
        last = self.last_state
        for field in STATE_FIELDS:
            data[f"last_state/{field}"] = np.asarray(getattr(last, field), dtype=float)
        return data

    def restore(self, scene, data):
        """Put back ``state_dict()`` output (``data``: a mapping name -> array) for
        ``scene``; an empty ``data`` leaves the observable unstarted."""
        if not data:
            return self
        # checkpoints written before mixtures have no last_state/species (all 0)
        last = State(**{f: data[f"last_state/{f}"] for f in STATE_ARRAYS
                        if f"last_state/{f}" in data},
                     time=float(data["last_state/time"]),
                     shear_offset=float(data["last_state/shear_offset"]))
        self.start(scene, last)
        self.n = int(data["n"])
        self.box = np.array(data["box"], dtype=float)
        self.area = float(self.box[0] * self.box[1])
        self.start_time = float(data["start_time"])
        self._times = [float(t) for t in data["times"]]
        self._durations = [float(t) for t in data["durations"]]
        for name, value in data.items():
            kind, _, key = name.partition("/")
            if kind == "series":
                key = self.renamed_series.get(key, key)
                arr = np.asarray(value, dtype=float)
                self._series[key] = [float(x) for x in arr] if arr.ndim == 1 else list(arr)
            elif kind == "histograms":
                self._histograms[key] = list(np.asarray(value, dtype=float))
        return self

    # -- data -------------------------------------------------------------------------
    @property
    def started(self):
        return hasattr(self, "_series")

    def _check_started(self):
        if not self.started:
            raise RuntimeError(f"{type(self).__name__}: call start(scene, state) first")

    def _check_samples(self):
        self._check_started()
        if self.n_samples == 0:
            raise RuntimeError(f"{type(self).__name__}: no complete sample recorded yet")

    def _record(self, **values):
        for key, value in values.items():
            self._series[key].append(value)

    def _record_histogram(self, key, density):
        self._histograms[key].append(np.asarray(density, dtype=float))

    @property
    def n_samples(self):
        """Number of complete samples (intervals) recorded so far."""
        if not self.started:
            return 0
        lengths = [len(v) for v in self._series.values()]
        return min(lengths) if lengths else 0

    def series(self):
        """dict key -> array of the per-sample values, first axis = sample (aligned,
        trimmed to complete samples); fresh copies, free to modify.

        The arrays are built from the recorded lists once per set of list lengths
        (series only grow, by ``_record``), not at every call.
        """
        if not self.started:
            return {}
        lengths = tuple((k, len(v)) for k, v in self._series.items())
        if self._series_arrays is None or self._series_arrays[0] != lengths:
            n = self.n_samples
            self._series_arrays = (lengths, {k: np.asarray(v[:n], dtype=float)
                                             for k, v in self._series.items()})
        return {k: v.copy() for k, v in self._series_arrays[1].items()}

    def times(self):
        """End time of each recorded sample (from the snapshots, else from the start
        time plus the interval lengths)."""
        if not self.started:
            return np.zeros(0)
        n = self.n_samples
        if self._times:
            return np.asarray(self._times[:n])
        return self.start_time + np.cumsum(self._durations)[:n]

    def resolve_cut(self, cut="auto", keys=None):
        """An integer cut: ``cut`` itself, or the largest MSER cut among the 1D series
        (or among ``keys``)."""
        if not isinstance(cut, str):          # an integer: no series to look at
            return statistics.resolve_cut(cut)
        s = self.series()
        chosen = [s[k] for k in (keys if keys is not None else s) if np.ndim(s[k]) == 1]
        return statistics.resolve_cut(cut, *chosen)

    def _means(self, cut, keys=None):
        """mean_with_error of each 1D series with one common cut."""
        c = self.resolve_cut(cut)
        s = self.series()
        return {k: statistics.mean_with_error(v, c) for k, v in s.items()
                if keys is None or k in keys}

    def _derived(self, f, keys, cut):
        """``statistics.function_of_means`` of f over the named series."""
        s = self.series()
        return statistics.function_of_means(f, [s[k] for k in keys], cut)

    # -- output -----------------------------------------------------------------------
    def unit(self, key):
        """Units of a series or result key ("1" if dimensionless or unknown)."""
        return self.units.get(key, DIMENSIONLESS)

    def parameters(self):
        """The observable's parameters (its attrs fields)."""
        return attrs.asdict(self, recurse=False)

    @classmethod
    def from_dict(cls, data):
        """Rebuild from ``to_dict()`` output. Run files written before ``mean``
        replaced ``local_mean`` (True: each snapshot's slab means, False: the imposed
        profile), and before ``EnergyBalance`` lost its slabs, are read into the current
        parameters of the built-in observables."""
        params = {k: v for k, v in data.items() if k != "type"}
        if cls.__module__.startswith("granflow.observables."):
            if "local_mean" in params:
                params.setdefault("mean", "snapshot" if params.pop("local_mean")
                                  else "imposed")
            fields = {f.name for f in attrs.fields(cls)} if attrs.has(cls) else set()
            for retired in ("mean", "slabs"):
                if retired not in fields:
                    params.pop(retired, None)
        return cls(**params)

    def to_dict(self):
        """JSON-able description (``granflow.observables.from_dict`` rebuilds it)."""
        return {"type": type(self).__name__, **self.parameters()}

    def to_hdf5(self, group, cut="auto"):
        """Write parameters, series, results and histograms into the h5py ``group``.

        Layout: attributes ``observable`` (class name), ``name``, ``needs`` and one per
        parameter; ``time`` (sample end times); ``series/<key>`` (attribute ``units``;
        the recorded series and the ``derived_series``);
        ``results/<key>`` holding the value, with attributes ``error``, ``units``,
        ``n_samples``, ``cut``, ``n_effective``, ``converged``, ``trending``;
        ``histograms/<key>/``
        with ``edges``, ``density``, ``error``.
        """
        group.attrs["observable"] = type(self).__name__
        group.attrs["name"] = self.name
        group.attrs["needs"] = self.needs
        for key, value in self.parameters().items():
            group.attrs[key] = value
        group.create_dataset("time", data=self.times()).attrs["units"] = TIME
        c = self.resolve_cut(cut)
        sg = group.create_group("series")
        for key, value in {**self.series(), **self.derived_series(c)}.items():
            sg.create_dataset(key, data=value).attrs["units"] = self.unit(key)
        group.attrs["cut"] = c
        rg = group.create_group("results")
        for key, est in self.result(c).items():
            est.to_hdf5(rg, key, self.unit(key))
        hists = self.histograms(c)
        if hists:
            hg = group.create_group("histograms")
            for key, h in hists.items():
                h.to_hdf5(hg.create_group(key))


def nan_estimate(n_samples=0, cut=0):
    """The Estimate reported where a quantity is undefined (for example the energy
    balance of an elastic or unsheared run)."""
    return statistics.Estimate(math.nan, math.nan, n_samples, cut, math.nan, False)
