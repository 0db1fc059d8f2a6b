"""``Run``: the driver behind ``Simulation.run`` - equilibrate, sample, stop, checkpoint.

Strain = time x shear rate. In a box without shear (``Periodic``) strain means time
(in the run's time unit): every "strain" below is then a duration.

A run has two phases.

1. **Equilibration** (not observed). ``equilibrate=<strain>`` runs that strain, in
   pieces of at most ``EQUILIBRATE_CHUNK``. ``equilibrate="auto"`` runs pieces of
   ``EQUILIBRATE_CHUNK`` strain, taking a cheap probe of the granular temperature T and
   of the per-snapshot order parameter S every ``sample_every``, and stops when both
   series look stationary: after at least ``EQUILIBRATE_MIN`` strain, the larger MSER
   cut of the two (``statistics.steady_state_start``) lies in the first third of the
   probes (a transient still under way puts the cut at the end of the MSER search
   range, half the series). It gives up after ``EQUILIBRATE_CAP`` strain and says so
   (``info["steady"]`` False); the measurement's own MSER cut then still applies.
2. **Measurement**: the observables are started on the state after equilibration and
   fed one interval of ``sample_every`` at a time (the protocol of
   ``granflow.observables.base``), up to ``strain``. With ``target_error`` (result
   name -> standard error) the run checks every ``TARGET_CHECK`` samples and stops as
   soon as every named error is reached: relative to the value for results with units
   (T, p, nu, ...), absolute for dimensionless ones (S, theta_p, ratios), and only
   where the blocking found its plateau (``Estimate.converged``). Whether the target
   or the strain ended the run is ``info["stopped_by"]``.

With ``out`` the whole run file (``granflow.io``) is rewritten atomically at the
start, every ``checkpoint_every`` wall-clock seconds and at the end. Every decision
above depends on sample counts only, never on the wall clock, so a run continued from
any checkpoint is bit for bit the run that was never stopped.
"""

import math
import os
import time

import attrs
import numpy as np

from . import statistics
from ._validate import non_negative, positive
from .errors import ParameterError
from .observables.driver import observe_interval
from .observables.kinematics import temperatures, total_temperature
from .progress import ProgressBar
from .results import NAMES, Results

EQUILIBRATE_CHUNK = 2.0   # strain per equilibration piece (and between "auto" tests)
EQUILIBRATE_MIN = 4.0     # strain: "auto" never calls a shorter run steady
EQUILIBRATE_CAP = 200.0   # strain: "auto" gives up after this much
TARGET_CHECK = 16         # samples between target-error checks
CHECKPOINT_EVERY = 30.0   # default wall-clock seconds between writes of the run file


def _strain(name, value):
    return positive(name, value, "(a strain: time x shear rate, or a time without shear)")


def _target(target_error):
    if target_error is None:
        return {}
    if not isinstance(target_error, dict):
        raise ParameterError(f"target_error must be a dict name -> error, got "
                             f"{target_error!r}")
    out = {}
    for name, err in target_error.items():
        if name not in NAMES:
            raise ParameterError(f"target_error names unknown result {name!r}; known: "
                                 f"{', '.join(NAMES)}")
        out[name] = positive(f"target_error[{name!r}]", err)
    return out


@attrs.define
class RunSettings:
    """What a run measures: ``strain`` (measured, after equilibration; the maximum
    with a target), ``equilibrate`` ("auto" or a strain), ``sample_every`` (strain),
    ``target_error`` (name -> error), ``checkpoint_every`` (wall-clock seconds)."""

    strain: float
    equilibrate: object = "auto"
    sample_every: float = 0.1
    target_error: dict = attrs.field(factory=dict)
    checkpoint_every: float = CHECKPOINT_EVERY

    @classmethod
    def checked(cls, strain, equilibrate, sample_every, target_error, checkpoint_every):
        """Validated settings (ParameterError with the reason otherwise)."""
        if strain is None:
            raise ParameterError("run needs strain=... (the strain to measure over)")
        strain = _strain("strain", strain)
        if equilibrate != "auto":
            if isinstance(equilibrate, str):
                raise ParameterError(f"equilibrate must be 'auto' or a strain >= 0, got "
                                     f"{equilibrate!r}")
            equilibrate = non_negative("equilibrate", equilibrate)
        every = _strain("sample_every", sample_every)
        if every > strain:
            raise ParameterError(f"sample_every ({every:g}) is longer than strain "
                                 f"({strain:g}): no sample would be taken")
        return cls(strain, equilibrate, every, _target(target_error),
                   positive("checkpoint_every", checkpoint_every))

    @property
    def total_samples(self):
        return int(round(self.strain / self.sample_every))

    def to_dict(self):
        return attrs.asdict(self)


@attrs.define
class RunProgress:
    """Where a run stands (all of it is checkpointed). ``phase``: "equilibrate",
    "measure" or "done"; equilibration pieces done, probes of T and S, strain run,
    whether "auto" found a steady state and from which strain; measured samples;
    engine collision count when the measurement started; wall-clock seconds; what
    stopped the run."""

    phase: str = "equilibrate"
    eq_chunks: int = 0
    eq_T: list = attrs.field(factory=list)
    eq_S: list = attrs.field(factory=list)
    eq_strain: float = 0.0
    steady: object = None
    steady_from: float = math.nan
    samples: int = 0
    collisions_start: int = 0
    wall_s: float = 0.0
    stopped_by: str = ""

    def to_dict(self):
        return attrs.asdict(self)


def _probe(state, scene):
    """(T, S) of one snapshot: the cheap equilibration probes."""
    tx, ty, tw = temperatures(state, scene)
    t = total_temperature(tx, ty, tw, type(scene.shape).rotating)
    th = 2.0 * np.asarray(state.angles)
    return t, math.hypot(float(np.mean(np.cos(th))), float(np.mean(np.sin(th))))


class Run:
    """One run of a ``Simulation``: its observables, settings, progress and file."""

    def __init__(self, simulation, observables, settings, progress=None, out=None):
        names = [o.name for o in observables]
        if len(set(names)) != len(names):
            raise ParameterError(f"observables must have distinct names, got {names}")
        self.simulation = simulation
        self.observables = list(observables)
        self.settings = settings
        self.progress = RunProgress() if progress is None else progress
        self.out = None if out is None else os.fspath(out)
        self._check_targets()
        self.results = None

    # -- settings ---------------------------------------------------------------------
    def _check_targets(self):
        have = {o.name for o in self.observables}
        for name in self.settings.target_error:
            if NAMES[name][0] not in have:
                raise ParameterError(f"target_error names {name!r}, but no observable "
                                     f"{NAMES[name][0]!r} is measured")

    def extend(self, strain=None, equilibrate=None, sample_every=None, target_error=None,
               checkpoint_every=None, out=None):
        """Continue this run with a longer ``strain`` or another ``target_error``;
        equilibrate and sample_every cannot change once set."""
        s = self.settings
        for name, new in (("equilibrate", equilibrate), ("sample_every", sample_every)):
            old = getattr(s, name)
            if new is not None and new != old:
                raise ParameterError(
                    f"this simulation's run has {name}={old!r}; a continued run keeps it "
                    "(start a new Simulation for other settings)")
        if strain is not None:
            strain = _strain("strain", strain)
            done = self.progress.samples * s.sample_every
            if strain < done - 1e-9 * s.sample_every:
                raise ParameterError(f"strain {strain:g} is less than the {done:g} "
                                     "already measured")
            s.strain = strain
        if target_error is not None:
            s.target_error = _target(target_error)
            self._check_targets()
        if checkpoint_every is not None:
            s.checkpoint_every = positive("checkpoint_every", checkpoint_every)
        if out is not None and os.fspath(out) != self.out:
            self.out = os.fspath(out)
        if self.progress.phase == "done":
            self.progress.phase = "measure"

    # -- driving ----------------------------------------------------------------------
    @property
    def rate(self):
        """Shear rate, or 1 for a box without shear (strain = time)."""
        g = self.simulation.scene.boundary.shear_rate
        return abs(g) if g != 0.0 else 1.0

    def execute(self, progress=True):
        """Run to the end of the settings (see the module docstring); returns Results."""
        self._session = time.monotonic()
        self._wall0 = self.progress.wall_s
        self._written = -math.inf
        self._coll0 = self.simulation.counters["collisions"]
        self._eq0 = self.progress.eq_strain  # equilibration strain before this session
        self._bar = ProgressBar(progress)
        try:
            self._write(force=True)
            while self.progress.phase == "equilibrate":
                self._equilibrate_piece()
                self._write()
            if self.progress.phase == "measure":
                self._measure()
            self.results = self._results()
            self._write(force=True, results=self.results)
        finally:
            self._bar.close()
        return self.results

    def _wall(self):
        return self._wall0 + (time.monotonic() - self._session)

    def _equilibrate_piece(self):
        s, p, sim = self.settings, self.progress, self.simulation
        if s.equilibrate == "auto":
            per = max(1, int(round(EQUILIBRATE_CHUNK / s.sample_every)))
            dt = s.sample_every / self.rate
            for _ in range(per):
                sim.advance(dt, record=False)
                t, order = _probe(sim.state, sim.scene)
                p.eq_T.append(t)
                p.eq_S.append(order)
            p.eq_chunks += 1
            n = len(p.eq_T)
            p.eq_strain = n * s.sample_every
            cut = max(statistics.steady_state_start(np.array(p.eq_T)),
                      statistics.steady_state_start(np.array(p.eq_S)))
            if p.eq_strain >= EQUILIBRATE_MIN - 1e-9 and cut <= n / 3:
                p.steady, p.steady_from = True, cut * s.sample_every
            elif p.eq_strain >= EQUILIBRATE_CAP - 1e-9:
                p.steady = False
            self._show("equilibrating", p.eq_strain, None)
            if p.steady is not None:
                self._begin_measurement()
        else:
            pieces = int(math.ceil(s.equilibrate / EQUILIBRATE_CHUNK))
            if p.eq_chunks < pieces:
                sim.advance(s.equilibrate / pieces / self.rate, record=False)
                p.eq_chunks += 1
                p.eq_strain = p.eq_chunks * s.equilibrate / pieces
                self._show("equilibrating", p.eq_strain, s.equilibrate)
            else:
                self._begin_measurement()

    def _begin_measurement(self):
        sim, p = self.simulation, self.progress
        state = sim.state
        for o in self.observables:
            o.start(sim.scene, state)
        p.collisions_start = sim.counters["collisions"]
        p.phase = "measure"

    def _measure(self):
        s, p, sim = self.settings, self.progress, self.simulation
        dt = s.sample_every / self.rate
        p.stopped_by = "strain"
        self._measure0 = (time.monotonic(), p.samples)
        while p.samples < s.total_samples:
            if s.target_error and p.samples and p.samples % TARGET_CHECK == 0 \
                    and self.target_met():
                p.stopped_by = "target"
                break
            observe_interval(sim, self.observables, dt)
            p.samples += 1
            if self._bar.due():
                self._show("measuring", p.samples * s.sample_every, s.strain)
            self._write()
        p.phase = "done"

    # -- targets, progress, results -----------------------------------------------------
    def _cut(self):
        return max([o.resolve_cut("auto") for o in self.observables if o.n_samples]
                   or [0])

    def current(self, names, cut=None):
        """name -> Estimate of the named results from the samples so far (only their
        observables are evaluated), with the common cut of the final results."""
        cut = self._cut() if cut is None else cut
        by_name = {o.name: o for o in self.observables if o.n_samples}
        cache, out = {}, {}
        for name in names:
            obs, key, _ = NAMES[name]
            if obs in by_name:
                if obs not in cache:
                    cache[obs] = by_name[obs].result(cut)
                out[name] = cache[obs][key]
        return out

    def target_met(self):
        """Whether every ``target_error`` is reached (see the module docstring)."""
        targets = self.settings.target_error
        units = {o.name: o for o in self.observables}
        for name, est in self.current(list(targets)).items():
            obs, key, _ = NAMES[name]
            err = float(est.error)
            scale = abs(float(est.value)) if units[obs].unit(key) != "1" else 1.0
            if not (est.converged and math.isfinite(err) and err <= targets[name] * scale):
                return False
        return True

    def _show(self, phase, done, total):
        if not self._bar.due():
            return
        p, sim = self.progress, self.simulation
        now = time.monotonic()
        rate = (sim.counters["collisions"] - self._coll0) / max(now - self._session, 1e-9)
        eta, errors, at_most = None, {}, False
        if phase == "equilibrating":
            eta, at_most = self._equilibration_eta(now, done, total)
        elif phase == "measuring":
            t0, n0 = self._measure0
            if p.samples > n0:
                eta = (now - t0) / (p.samples - n0) * (self.settings.total_samples
                                                       - p.samples)
                at_most = bool(self.settings.target_error)  # it may stop sooner
            for name, est in self.current(["S", "T"]).items():
                if name == "T":
                    errors[name] = f"{100 * est.error / abs(est.value):.2g}%"
                else:
                    errors[name] = f"{est.error:.2g}"
        self._bar.update(phase, done, total, rate, eta, errors, at_most)

    def _equilibration_eta(self, now, done, total):
        """(seconds left for the whole run, whether that is an upper bound), from the
        wall time per strain of this session's equilibration so far: the rest of the
        equilibration plus the measurement's strain (an upper bound with a target
        error). During an "auto" equilibration, whose end is not known, the pair
        (lower, upper): it may end at the next check, or run on to EQUILIBRATE_CAP."""
        run = done - self._eq0
        if run <= 0.0:
            return None, False
        per_strain = (now - self._session) / run
        measure = per_strain * self.settings.strain
        if total is None:
            return (measure, measure + per_strain * max(EQUILIBRATE_CAP - done, 0.0)), False
        return measure + per_strain * max(total - done, 0.0), bool(self.settings.target_error)

    def info(self):
        """The run counters and how equilibration and stopping went (JSON-able)."""
        s, p, sim = self.settings, self.progress, self.simulation
        measuring = p.phase != "equilibrate"
        return {"collisions": int(sim.counters["collisions"] - p.collisions_start)
                if measuring else 0,
                "strain": p.samples * s.sample_every, "wall_s": round(self._wall(), 3),
                "samples": p.samples, "sample_every": s.sample_every,
                "time": sim.time, "equilibrate": s.equilibrate,
                "equilibrate_strain": p.eq_strain,
                "steady": p.steady if s.equilibrate == "auto" else None,
                "steady_from": p.steady_from, "phase": p.phase,
                "stopped_by": p.stopped_by,
                "target_met": self.target_met() if (s.target_error and p.samples)
                else None}

    def _results(self):
        return Results.from_observables(self.observables, self.info(), path=self.out)

    def _write(self, force=False, results=None):
        """Rewrite the run file atomically if ``out`` is set and a write is due."""
        if self.out is None:
            return
        now = time.monotonic()
        if not force and now - self._written < self.settings.checkpoint_every:
            return
        from .io import write_run

        self.progress.wall_s = self._wall()
        if results is None and self.progress.samples:
            results = self._results()
        write_run(self.out, self, results)
        self._written = time.monotonic()


def default_observables():
    """The paper's set (``granflow.observables.paper()``)."""
    from .observables import paper

    return paper()


def check_new_file(out):
    """ParameterError if ``out`` exists (a run never overwrites another run's file)."""
    if out is not None and os.path.exists(out):
        raise ParameterError(f"{os.fspath(out)} exists: continue that run with "
                             "granflow.load(path).simulation().run() (or "
                             "`granflow run --resume`), or choose another out")


__all__ = ["CHECKPOINT_EVERY", "EQUILIBRATE_CAP", "EQUILIBRATE_CHUNK", "EQUILIBRATE_MIN",
           "Run", "RunProgress", "RunSettings", "TARGET_CHECK",
           "check_new_file", "default_observables"]
