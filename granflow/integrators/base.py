"""The abstract ``Integrator``: how a ``State`` is advanced in time.

An integrator composes a scene's ``Shape``, ``CollisionRule`` and ``Boundary`` kernels
into a compiled loop. ``integrator.bind(scene, state)`` returns an engine with

* ``advance(duration, record=True) -> CollisionLog | None``: advance exactly by
  ``duration`` and synchronise every body;
* ``state() -> State``: a copy of the current state;
* ``counters -> dict``: event counts (at least ``collisions``);
* ``energy_lost``: kinetic energy lost in collisions since binding;
* ``checkpoint() -> dict`` of numpy arrays, from which
  ``integrator.restore(scene, checkpoint)`` rebuilds an engine that continues bit for
  bit as the original would have.
"""

import abc

import numpy as np

from ..errors import OverlapError, ParameterError
from ..state import State


class Integrator(abc.ABC):
    """Advances a state by composing the scene's kernels. Subclasses are attrs classes."""

    @abc.abstractmethod
    def bind(self, scene, state):
        """An engine running ``state`` under ``scene`` (see the module docstring)."""

    @abc.abstractmethod
    def restore(self, scene, checkpoint):
        """An engine continuing exactly from ``engine.checkpoint()`` output."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """A JSON-able description of the integrator's settings."""


class CheckpointArrays:
    """Engines whose whole state is numpy arrays plus ``time`` and ``energy_lost``: the
    class attribute ``CHECKPOINT_ARRAYS`` names the arrays. Bodies live in ``pos``,
    ``vel``, ``ang``, ``angv``, the box in ``geo[:2]``, the shear offset in ``fs[1]``
    (both loops keep it there); subclasses provide ``overlapping_pairs()``."""

    CHECKPOINT_ARRAYS = ()
    F_OFFSET = 1  # index of the shear offset in ``fs``

    def _take_bodies(self, integrator, scene, state):
        """Keep the integrator, the scene and the bodies of a prepared ``state``
        (``prepared_state``): its time and contiguous copies the loop works on."""
        self.scene = scene
        self.integrator = integrator
        self.time = state.time
        self.energy_lost = 0.0
        self.pos = np.ascontiguousarray(state.positions)
        self.vel = np.ascontiguousarray(state.velocities)
        self.ang = np.ascontiguousarray(state.angles)
        self.angv = np.ascontiguousarray(state.angular_velocities)

    def _refuse_overlaps(self):
        """Raise OverlapError naming the pairs if the bodies overlap now."""
        pairs = self.overlapping_pairs()
        if pairs:
            shown = ", ".join(f"({i}, {j})" for i, j in pairs[:10])
            more = f" and {len(pairs) - 10} more" if len(pairs) > 10 else ""
            raise OverlapError(
                f"the initial state has {len(pairs)} overlapping pairs of bodies: "
                f"{shown}{more}. Move them apart (granflow.initial_state makes "
                "overlap-free states) or check the box size and shape.")

    def state(self):
        """A State copy at the current time (every body synchronised)."""
        return State(self.pos.copy(), self.vel.copy(), self.ang.copy(), self.angv.copy(),
                     self.geo[:2].copy(), self.time,
                     float(self.fs[self.F_OFFSET]) % self.geo[0])

    def checkpoint(self):
        """Everything the engine needs to continue exactly: dict name -> numpy array."""
        data = {name: getattr(self, name).copy() for name in self.CHECKPOINT_ARRAYS}
        data["time"] = np.array(self.time)
        data["energy_lost"] = np.array(self.energy_lost)
        return data

    @classmethod
    def _from_arrays(cls, integrator, scene, checkpoint):
        """A bare engine holding the checkpoint's arrays (the subclass checks the scene
        and sets the rest)."""
        missing = [k for k in cls.CHECKPOINT_ARRAYS + ("time", "energy_lost")
                   if k not in checkpoint]
        if missing:
            raise ParameterError(f"checkpoint lacks {missing}: it is corrupt, from "
                                 "another integrator or another version of granflow")
        engine = cls.__new__(cls)
        engine.scene = scene
        engine.integrator = integrator
        for name in cls.CHECKPOINT_ARRAYS:
            setattr(engine, name, np.array(checkpoint[name]))
        engine.time = float(checkpoint["time"])
        engine.energy_lost = float(checkpoint["energy_lost"])
        return engine
