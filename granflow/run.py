"""``Run``: the driver behind ``Simulation.run`` - equilibrate, sample, stop, checkpoint.

Strain = time x shear rate. In a box without shear (``Periodic``) strain means time
(in the run's time unit): every "strain" below is then a duration.

A run has two phases.

1. **Equilibration** (not observed). ``equilibrate=<strain>`` runs that strain, in
   pieces of at most ``EQUILIBRATE_CHUNK``. ``equilibrate="auto"`` runs pieces of
   ``EQUILIBRATE_CHUNK`` strain and stops when probes of T and S are stationary
   (``granflow.equilibration``: no transient, no drift). It gives up after
   ``EQUILIBRATE_CAP`` strain and says why (``info["steady"]`` False,
   ``info["steady_note"]``); the measurement's own MSER cut then still applies. A scene
   that has no steady state (an elastic rule under shear, an inelastic one without)
   is said so before anything runs (``NoSteadyStateWarning``); "auto" then does not
   search for one and the measurement starts at once.
2. **Measurement**: the observables are started on the state after equilibration and
   fed one interval of ``sample_every`` at a time (the protocol of
   ``granflow.observables.base``), up to ``strain``. With ``target_error`` (result
   name -> standard error) the run checks at ``stopping.target_check_due`` sample counts
   (every 16 samples at first, 10 checks per doubling later) and stops once every
   named error has been reached at every check over the last third of the run
   (``granflow.stopping``; ``progress.target_met_since``): relative to the value for
   results with units (T, p, nu, ...), absolute for dimensionless ones (S, theta_p,
   ratios), and only where the error can be trusted (the blocking found its plateau and
   the series does not trend, ``Estimate.trusted``). Whether the target or the strain
   ended the run is ``info["stopped_by"]``; which target is not met, and why, is
   ``info["target_unmet"]``. The progress line shows the same test.

A run is given its output (``granflow.io.RunFile`` for ``out=path``, or any object
with the same ``path`` and ``write(record)``): the run hands it a ``RunRecord`` of
everything a run file holds, at the start, every ``checkpoint_every`` wall-clock
seconds and at the end; the output never reaches into the run. Every decision
above depends on sample counts only, never on the wall clock, so a run continued from
any checkpoint is bit for bit the run that was never stopped.
"""

import math
import os
import time
import warnings

import attrs

from . import equilibration
from ._validate import non_negative, positive
from .equilibration import EQUILIBRATE_CAP, EQUILIBRATE_CHUNK, EQUILIBRATE_MIN
from .errors import NoSteadyStateWarning, ParameterError
from .observables import paper
from .observables.driver import observe_interval
from .observables.kinematics import area_fraction
from .progress import ProgressBar
from .results import Results, check_names, measurable, names_of
from .stopping import (estimates_so_far, target_check_due, target_held, target_status,
                       units_of)

CHECKPOINT_EVERY = 30.0   # default wall-clock seconds between writes of the run file


def _strain(name, value):
    return positive(name, value, "(a strain: time x shear rate, or a time without shear)")


def _target(target_error):
    if target_error is None:
        return {}
    if not isinstance(target_error, dict):
        raise ParameterError(f"target_error must be a dict name -> error, got "
                             f"{target_error!r}")
    return {str(name): positive(f"target_error[{name!r}]", err)
            for name, err in target_error.items()}


@attrs.define
class RunSettings:
    """What a run measures: ``strain`` (measured, after equilibration; the maximum
    with a target), ``equilibrate`` ("auto" or a strain), ``sample_every`` (strain),
    ``target_error`` (name -> error), ``checkpoint_every`` (wall-clock seconds),
    ``seed`` (of the initial state, if the caller says: recorded, not used)."""

    strain: float
    equilibrate: object = "auto"
    sample_every: float = 0.1
    target_error: dict = attrs.field(factory=dict)
    checkpoint_every: float = CHECKPOINT_EVERY
    seed: object = None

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
    whether "auto" found a steady state, from which strain, and if not why
    (``steady_note``); measured samples; the sample count since which every target
    error has been met at each check (None if not at the last one); engine collision
    count when the measurement started; wall-clock seconds; what stopped the run."""

    phase: str = "equilibrate"
    eq_chunks: int = 0
    eq_T: list = attrs.field(factory=list)
    eq_S: list = attrs.field(factory=list)
    eq_strain: float = 0.0
    steady: object = None
    steady_from: float = math.nan
    steady_note: str = ""
    samples: int = 0
    target_met_since: object = None
    collisions_start: int = 0
    wall_s: float = 0.0
    stopped_by: str = ""

    def to_dict(self):
        return attrs.asdict(self)


@attrs.frozen
class RunRecord:
    """What a run's output receives at a checkpoint: the ``scene``, the
    ``integrator``'s ``to_dict()``, the (started) ``observables``, the ``settings`` and
    ``progress``, the run counters ``info``, the synchronised ``state``, the engine's
    ``checkpoint()`` arrays, and the ``results`` so far (None before the first sample).
    """

    scene: object
    integrator: dict
    observables: list
    settings: RunSettings
    progress: RunProgress
    info: dict
    state: object
    checkpoint: dict
    results: object = None


class Run:
    """One run of a ``Simulation``: its observables, settings, progress and output
    (None: no file; else an object with ``path`` and ``write(RunRecord)``, such as
    ``granflow.io.RunFile``)."""

    def __init__(self, simulation, observables, settings, progress=None, output=None):
        check_names(observables)
        for o in observables:
            if not o.applies_to(simulation.scene):
                why = (o.applies_to.__doc__ or "").strip().splitlines()[0:1]
                raise ParameterError(
                    f"{type(o).__name__} does not apply to this scene "
                    f"({simulation.scene.shape!r}, {type(simulation.scene.rule).__name__}"
                    f"{': ' + why[0] if why else ''}): leave it out "
                    "(observables.paper(scene) chooses those that apply)")
        self.simulation = simulation
        state = simulation.state   # the number of bodies and the box stay as they are
        self.n_bodies = state.n
        self.area_fraction = area_fraction(simulation.scene, state)
        self.observables = list(observables)
        self.settings = settings
        self.progress = RunProgress() if progress is None else progress
        self.output = output
        self._check_targets()
        self.results = None

    # -- settings ---------------------------------------------------------------------
    def _check_targets(self):
        scene = self.simulation.scene
        for name in self.settings.target_error:
            if not measurable(name, self.observables, scene):
                raise ParameterError(f"target_error names {name!r}, which this run does "
                                     "not measure; it measures: "
                                     f"{', '.join(names_of(self.observables, scene))}")

    @property
    def out(self):
        """The path of the run's output file, or None."""
        return None if self.output is None else self.output.path

    def extend(self, strain=None, equilibrate=None, sample_every=None, target_error=None,
               checkpoint_every=None, output=None):
        """Continue this run with a longer ``strain`` or another ``target_error``
        (``output``: write to this output from now on); equilibrate and sample_every
        cannot change once set."""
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
        if output is not None:
            self.output = output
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
        possible, why = equilibration.steady_state_possible(self.simulation.scene)
        if not possible and self.progress.phase != "done":
            warnings.warn(f"{why}; results are measured anyway and drift",
                          NoSteadyStateWarning, stacklevel=3)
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
        s, p = self.settings, self.progress
        if equilibration.equilibrate_piece(self.simulation, s, p, self.rate):
            self._begin_measurement()
        else:
            self._show("equilibrating", p.eq_strain,
                       None if s.equilibrate == "auto" else s.equilibrate)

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
            if s.target_error and target_check_due(p.samples):
                if not self.target_met():
                    p.target_met_since = None
                elif p.target_met_since is None:
                    p.target_met_since = p.samples
                if target_held(p.target_met_since, p.samples):
                    p.stopped_by = "target"
                    break
            observe_interval(sim, self.observables, dt)
            p.samples += 1
            if self._bar.due():
                self._show("measuring", p.samples * s.sample_every, s.strain)
            self._write()
        p.phase = "done"

    # -- targets, progress, results -----------------------------------------------------
    def target_status(self, cut=None):
        """name -> "" if its ``target_error`` is reached, else why not
        (``stopping.target_status`` on the samples so far)."""
        targets = list(self.settings.target_error)
        return target_status(self.settings.target_error,
                             estimates_so_far(self.observables, targets, cut),
                             units_of(self.observables, targets))

    def target_met(self):
        """Whether every ``target_error`` is reached (see the module docstring)."""
        return not any(self.target_status().values())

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
            errors = self._progress_errors()
        self._bar.update(phase, done, total, rate, eta, errors, at_most)

    def _progress_errors(self):
        """name -> text of the progress line: the target errors with the stopping
        rule's verdict ("met", or why not), else the errors of S and T."""
        targets = self.settings.target_error
        if targets:
            return {name: ("met" if not why else why.split(":")[0])
                    for name, why in self.target_status().items()}
        names = [n for n in ("S", "T") if measurable(n, self.observables)]
        units = units_of(self.observables, names)
        out = {}
        for name, est in estimates_so_far(self.observables, names).items():
            if units[name] != "1" and est.value:
                text = f"{100 * est.error / abs(est.value):.2g}%"
            else:
                text = f"{est.error:.2g}"
            out[name] = text + ("" if est.trusted else " (lower bound)")
        return out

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
        unmet = self.target_status() if (s.target_error and p.samples) else None
        return {"collisions": int(sim.counters["collisions"] - p.collisions_start)
                if measuring else 0,
                "strain": p.samples * s.sample_every, "wall_s": round(self._wall(), 3),
                "samples": p.samples, "sample_every": s.sample_every,
                "time": sim.time, "equilibrate": s.equilibrate,
                "equilibrate_strain": p.eq_strain,
                "steady": p.steady if s.equilibrate == "auto" else None,
                "steady_from": p.steady_from, "steady_note": p.steady_note,
                "phase": p.phase, "stopped_by": p.stopped_by,
                "target_met": None if unmet is None else not any(unmet.values()),
                "target_unmet": None if unmet is None else
                {k: v for k, v in unmet.items() if v}}

    def _results(self):
        return Results.from_observables(self.observables, self.info(), path=self.out,
                                        scene=self.simulation.scene,
                                        n_bodies=self.n_bodies,
                                        area_fraction=self.area_fraction,
                                        seed=self.settings.seed)

    def record(self, results=None):
        """The ``RunRecord`` of the run as it stands (``results``: its current
        ``Results``, computed here if there are samples and none are given)."""
        sim = self.simulation
        if results is None and self.progress.samples:
            results = self._results()
        info = self.info() if results is None else dict(results.info)
        return RunRecord(sim.scene, sim.integrator.to_dict(), self.observables,
                         self.settings, self.progress, info, sim.state, sim.checkpoint(),
                         results)

    def _write(self, force=False, results=None):
        """Hand the output a record if there is one and a write is due."""
        if self.output is None:
            return
        now = time.monotonic()
        if not force and now - self._written < self.settings.checkpoint_every:
            return
        self.progress.wall_s = self._wall()
        self.output.write(self.record(results))
        self._written = time.monotonic()


def default_observables(scene=None):
    """The paper's set for ``scene`` (``granflow.observables.paper(scene)``)."""
    return paper(scene)


def check_new_file(out):
    """ParameterError if ``out`` exists (a run never overwrites another run's file)."""
    if out is not None and os.path.isdir(out):
        raise ParameterError(f"{os.fspath(out)} is a folder: give a file name for the run "
                             "file (for example a path ending in .h5)")
    if out is not None and os.path.exists(out):
        raise ParameterError(f"{os.fspath(out)} exists: continue that run with "
                             "granflow.resume(path).run() (or "
                             "`granflow run --resume`), or choose another out")


__all__ = ["CHECKPOINT_EVERY", "EQUILIBRATE_CAP", "EQUILIBRATE_CHUNK", "EQUILIBRATE_MIN",
           "Run", "RunProgress", "RunRecord", "RunSettings", "check_new_file",
           "default_observables"]
