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
