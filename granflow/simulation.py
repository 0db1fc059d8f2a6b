"""``Simulation``: a scene, a state and an integrator, advanced in time."""

from .errors import ParameterError
from .integrators import EventDriven, Integrator
from .scene import Scene
from .state import State


class Simulation:
    """Runs ``integrator`` (default ``EventDriven()``) on a copy of ``state``.

    The state is copied and validated (finite numbers, matching shapes, no overlapping
    bodies); later edits of the caller's arrays do not reach the simulation.
    """

    def __init__(self, scene, state, integrator=None):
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

    @classmethod
    def from_checkpoint(cls, scene, checkpoint, integrator=None):
        """A Simulation continuing bit for bit from ``sim.checkpoint()`` output."""
        integrator = EventDriven() if integrator is None else integrator
        sim = cls.__new__(cls)
        sim.scene = scene
        sim.integrator = integrator
        sim.engine = integrator.restore(scene, checkpoint)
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
