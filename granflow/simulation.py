"""``Simulation``: a scene, a state and an integrator, advanced in time and run."""

import os

from ._validate import non_negative_integer
from .errors import GranflowError, ParameterError
from .integrators import EventDriven, Integrator
from .io.write import RunFile
from .run import CHECKPOINT_EVERY, Run, RunSettings, check_new_file, default_observables
from .scene import Scene
from .state import State


class Simulation:
    """Runs ``integrator`` (default ``EventDriven()``) on a copy of ``state``.

    The state is copied and validated (finite numbers, matching shapes, no overlapping
    bodies); later edits of the caller's arrays do not reach the simulation.
    ``observables``: what ``run`` measures (default ``granflow.observables.paper()``).
    """

    def __init__(self, scene, state, integrator=None, observables=None):
        if not isinstance(scene, Scene):
            raise ParameterError(f"scene must be a granflow.Scene, got {scene!r}")
        if not isinstance(state, State):
            raise ParameterError(f"state must be a granflow.State, got {state!r}")
        integrator = EventDriven() if integrator is None else integrator
        if not isinstance(integrator, Integrator):
            raise ParameterError(f"integrator must be a granflow Integrator, got {integrator!r}")
        self.scene = scene
        self.integrator = integrator
        self.engine = integrator.bind(scene, state)
        self.observables = None if observables is None else list(observables)
        self._run = None

    @classmethod
    def from_checkpoint(cls, scene, checkpoint, integrator=None, observables=None,
                        run=None):
        """A Simulation continuing bit for bit from ``sim.checkpoint()`` output.

        run: (settings, progress, out) of a ``Simulation.run`` to continue - a
        ``granflow.run.RunSettings``, its ``RunProgress`` and the run file - as
        ``granflow.resume(path)`` passes them; ``observables`` are then the run's,
        restored to their checkpoint.
        """
        integrator = EventDriven() if integrator is None else integrator
        sim = cls.__new__(cls)
        sim.scene = scene
        sim.integrator = integrator
        sim.engine = integrator.restore(scene, checkpoint)
        sim.observables = None if observables is None else list(observables)
        sim._run = None
        if run is not None:
            settings, progress, out = run
            sim._run = Run(sim, sim.observables, settings, progress, output=RunFile(out))
        return sim

    def checkpoint(self):
        """dict of numpy arrays from which ``Simulation.from_checkpoint`` continues
        exactly (see ``Integrator``)."""
        return self.engine.checkpoint()

    @property
    def state(self):
        """A copy of the current state (every body synchronised to the current time)."""
        return self.engine.state()

    @property
    def time(self):
        """Current simulation time."""
        return self.engine.time

    @property
    def counters(self):
        """Event counts since the simulation was built (collisions, crossings, ...)."""
        return self.engine.counters

    @property
    def energy_lost(self):
        """Kinetic energy lost in collisions since the simulation was built."""
        return self.engine.energy_lost

    def advance(self, duration, record=True):
        """Advance exactly by ``duration``; returns the CollisionLog of that interval.

        With ``record=False`` only counts are kept (a loop without logging is compiled)
        and None is returned.
        """
        return self.engine.advance(duration, record=record)

    def run(self, strain=None, equilibrate=None, sample_every=None, out=None,
            target_error=None, progress=True, observables=None, checkpoint_every=None,
            seed=None):
        """Equilibrate, then measure the observables over ``strain``; returns (and
        keeps as ``self.results``) the ``Results``.

        strain: strain to measure (time x shear rate; time without shear), the maximum
        if ``target_error`` is given. equilibrate: "auto" (default: until a steady
        state is detected, see ``granflow.run``) or a strain run unobserved.
        sample_every: strain between samples (default 0.1). out: HDF5 run file
        (``granflow.io``; rewritten atomically every ``checkpoint_every`` wall-clock
        seconds, default 30, and at the end; an existing file is never overwritten).
        target_error: result name -> standard error to stop at (relative for results
        with units such as T, absolute for dimensionless ones such as S). progress: a
        status line on stderr if it is a terminal. seed: the seed the initial state was
        made with, recorded in the run file (``granflow summary`` shows it; nothing
        else uses it). observables: default those of the
        constructor, else ``granflow.observables.paper(scene)``.

        Calling ``run`` again continues the same run (longer ``strain``, another
        ``target_error``); a Simulation from ``granflow.resume(path)`` continues the
        file's run, and ``run()`` without arguments finishes it.
        """
        if self._run is None:
            check_new_file(out)
            obs = observables if observables is not None else self.observables
            obs = default_observables(self.scene) if obs is None else list(obs)
            settings = RunSettings.checked(
                strain, "auto" if equilibrate is None else equilibrate,
                0.1 if sample_every is None else sample_every, target_error,
                CHECKPOINT_EVERY if checkpoint_every is None else checkpoint_every)
            if seed is not None:
                settings.seed = non_negative_integer("seed", seed)
            self._run = Run(self, obs, settings,
                            output=None if out is None else RunFile(out))
            self.observables = self._run.observables
        else:
            if observables is not None and list(observables) != self._run.observables:
                raise ParameterError("this simulation's run already has its observables; "
                                     "start a new Simulation to measure others")
            output = None
            if out is not None and os.fspath(out) != self._run.out:
                check_new_file(out)
                output = RunFile(out)
            self._run.extend(strain, equilibrate, sample_every, target_error,
                             checkpoint_every, output)
        return self._run.execute(progress)

    @property
    def results(self):
        """The ``Results`` of the last ``run`` (read-only)."""
        if self._run is None or self._run.results is None:
            raise GranflowError("no results yet: call sim.run(strain=...) first (or "
                                "granflow.load(path) for a run file)")
        return self._run.results
