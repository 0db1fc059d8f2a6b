"""Exceptions raised by granflow.

Every message says what is wrong and how to fix it.
"""


class GranflowError(Exception):
    """Base class of every error granflow raises on purpose."""


class ParameterError(GranflowError, ValueError):
    """A parameter of a shape, rule, boundary, state or run is invalid."""


class OverlapError(GranflowError, ValueError):
    """A state handed to granflow has overlapping bodies."""


class InelasticCollapse(GranflowError, RuntimeError):
    """The collision rate diverged: a few bodies collide ever faster at one instant.

    Attributes: ``time`` (simulation time at which it was detected), ``particles``
    (indices of the bodies involved), ``collisions`` (how many collisions those
    bodies had within the vanishing interval) and ``log`` (the CollisionLog of the
    interrupted ``advance`` call up to the collapse, or None if it was not recorded).
    The simulation's state stays as it was at the collapse.
    """

    def __init__(self, message, time=float("nan"), particles=(), collisions=0, log=None):
        super().__init__(message)
        self.log = log
        self.time = time
        self.particles = tuple(int(p) for p in particles)
        self.collisions = int(collisions)


class NoSteadyStateWarning(UserWarning):
    """A run was asked to find a steady state that its scene cannot reach (an elastic
    rule under shear heats without bound; an inelastic one without shear cools
    towards rest). The run goes on; its results are flagged."""
