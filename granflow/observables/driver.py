"""``observe``: the reference sampling loop of the ``Observable`` protocol.

``Simulation.run`` is the full-featured driver (files, checkpoints, target errors);
this function is the minimal one, for scripts and tests, and documents the protocol in
code.

Quantities that several observables derive from the same log or snapshot (slab sums,
relative velocities, collisional stress) are computed once per interval: the driver
passes a ``shared.Shared`` as the keyword ``shared`` to each ``collisions`` and
``sample`` whose signature has it, and calls the others as the protocol says.
"""

import functools
import inspect

from ..errors import ParameterError
from .shared import Shared


def observe(simulation, observables, duration, every, equilibrate=0.0):
    """Run ``simulation`` for ``equilibrate`` (not observed), then ``duration`` in
    intervals of ``every``, feeding each observable.

    The log is recorded only if an observable needs it.

    Parameters
    ----------
    simulation : Simulation
        Advanced in place.
    observables : list of Observable
        Started on the state after ``equilibrate``.
    duration : float
        Time measured (the simulation's time unit; strain = time x shear rate),
        rounded to a whole number of intervals.
    every : float
        Length of one interval, > 0.
    equilibrate : float
        Time run first, unobserved. Default 0.

    Returns
    -------
    list of Observable
        ``observables``, fed; ``collect`` gives their results.
    """
    if not every > 0:
        raise ParameterError(f"every must be > 0, got {every!r}")
    count = int(round(duration / every))
    if count < 1:
        raise ParameterError(f"duration {duration!r} holds no interval of {every!r}")
    if equilibrate > 0:
        simulation.advance(equilibrate, record=False)
    state = simulation.state
    for o in observables:
        o.start(simulation.scene, state)
    for _ in range(count):
        observe_interval(simulation, observables, every)
    return observables


def observe_interval(simulation, observables, duration):
    """Advance by one sampling interval and feed it to the observables: the collision
    log of the interval (recorded only if one needs it), then the state at its end,
    each with its ``Shared`` to the observables that take it."""
    scene = simulation.scene
    wants_log = [o for o in observables if o.needs in ("log", "both")]
    log = simulation.advance(duration, record=bool(wants_log))
    if wants_log:
        shared = Shared(scene, log=log, duration=duration)
        for o in wants_log:
            if takes_shared(type(o), "collisions"):
                o.collisions(log, duration, shared=shared)
            else:
                o.collisions(log, duration)
    wants_state = [o for o in observables if o.needs in ("snapshots", "both")]
    if wants_state:
        state = simulation.state
        shared = Shared(scene, state=state)
        for o in wants_state:
            if takes_shared(type(o), "sample"):
                o.sample(state, shared=shared)
            else:
                o.sample(state)


@functools.cache
def takes_shared(cls, method):
    """Whether ``cls.<method>`` has a parameter ``shared`` (read once per class)."""
    return "shared" in inspect.signature(getattr(cls, method)).parameters
