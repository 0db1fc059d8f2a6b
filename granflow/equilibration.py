"""When a run is steady: the equilibration policy of ``Simulation.run``.

A steady state is a balance of energy input and loss. Under shear (``Boundary.sheared``)
the shear work heats the bodies and only a dissipative rule (``CollisionRule.dissipative``)
can balance it: an elastic sheared system heats without bound (viscous heating, T
growing like strain^2). Without shear nothing feeds energy in: elastic bodies are in
equilibrium, inelastic ones cool towards rest (Haff's law) and collapse.
``steady_state_possible`` says which, before anything runs.

``equilibration="auto"`` takes a cheap probe of the granular temperature T and of the
per-snapshot order parameter S (``probe``) every sample interval and calls the run
steady (``verdict``) when, after at least ``EQUILIBRATE_MIN`` strain, for each probe

1. the MSER cut (``statistics.steady_state_start``) lies in the first third of the
   probes (a transient still under way puts the cut at the end of the MSER search
   range, half the series), and
2. the probes after the cut show no trend (``statistics.trend``: the halves of the
   tail agree within ``statistics.TREND_Z`` standard errors), so a slow drift that
   MSER cannot see, such as steady heating, is not called steady.

It gives up after ``EQUILIBRATE_CAP`` strain and says why.
"""

import math

import numpy as np

from . import statistics
from .observables.kinematics import temperatures, total_temperature

EQUILIBRATE_CHUNK = 2.0   # strain per equilibration piece (and between "auto" tests)
EQUILIBRATE_MIN = 4.0     # strain: "auto" never calls a shorter run steady
EQUILIBRATE_CAP = 200.0   # strain: "auto" gives up after this much


def steady_state_possible(scene):
    """Whether the scene can reach a steady state (module docstring).

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    possible : bool
    why : str
        "" if possible, else the reason.
    """
    sheared = scene.boundary.sheared
    lossy = scene.rule.dissipative
    if sheared and not lossy:
        return False, ("no steady state exists: an elastic rule under shear heats "
                       "without bound (nothing dissipates the shear work)")
    if lossy and not sheared:
        return False, ("no steady state exists: inelastic bodies without shear cool "
                       "towards rest (nothing feeds energy in)")
    return True, ""


def probe(state, scene):
    """(T, S) of one snapshot: the cheap equilibration probes (T about each snapshot's
    slab means; S the modulus of the snapshot's mean of exp(2 i theta), 0 for bodies
    without orientation)."""
    tx, ty, tw = temperatures(state, scene, mean="snapshot")
    t = total_temperature(tx, ty, tw, scene.spinning)
    if not scene.shape.oriented:
        return t, 0.0
    th = 2.0 * np.asarray(state.angles)
    return t, math.hypot(float(np.mean(np.cos(th))), float(np.mean(np.sin(th))))


def verdict(eq_T, eq_S, strain, sample_every):
    """(steady, steady_from, why) of the "auto" test on the probe series after
    ``strain`` of equilibration: steady True with the strain the steady state starts
    from, False once the cap is reached (``why`` says what failed), None to go on."""
    n = len(eq_T)
    why = []
    cut = 0
    for name, series in (("T", np.asarray(eq_T)), ("S", np.asarray(eq_S))):
        c = statistics.steady_state_start(series)
        cut = max(cut, c)
        if c > n / 3:
            why.append(f"{name} has a transient until strain {c * sample_every:g}")
        elif statistics.trend(series[c:])[1]:
            why.append(f"{name} is still drifting")
    if strain >= EQUILIBRATE_MIN - 1e-9 and not why:
        return True, cut * sample_every, ""
    if strain >= EQUILIBRATE_CAP - 1e-9:
        return False, math.nan, (f"no steady state within strain {strain:g} (the cap): "
                                 + "; ".join(why or ["too short"]))
    return None, math.nan, ""


def equilibrate_piece(sim, settings, progress, rate):
    """Run one piece of a run's equilibration on ``sim`` and record it in
    ``progress`` (a ``granflow.run.RunProgress``); True once the measurement should
    begin.

    ``settings.equilibrate`` "auto": ``EQUILIBRATE_CHUNK`` strain of probes, one every
    ``settings.sample_every``, then the ``verdict`` (a scene with no steady state begins
    measuring at once, ``progress.steady_note`` says why); a strain: that strain in
    pieces of at most ``EQUILIBRATE_CHUNK``. ``rate``: strain per unit time.
    """
    p = progress
    if settings.equilibrate == "auto":
        possible, why = steady_state_possible(sim.scene)
        if not possible:
            p.steady, p.steady_note = False, why
            return True
        per = max(1, int(round(EQUILIBRATE_CHUNK / settings.sample_every)))
        dt = settings.sample_every / rate
        for _ in range(per):
            sim.advance(dt, record=False)
            t, order = probe(sim.state, sim.scene)
            p.eq_T.append(t)
            p.eq_S.append(order)
        p.eq_chunks += 1
        p.eq_strain = len(p.eq_T) * settings.sample_every
        p.steady, p.steady_from, p.steady_note = verdict(
            p.eq_T, p.eq_S, p.eq_strain, settings.sample_every)
        return p.steady is not None
    pieces = int(math.ceil(settings.equilibrate / EQUILIBRATE_CHUNK))
    if p.eq_chunks >= pieces:
        return True
    sim.advance(settings.equilibrate / pieces / rate, record=False)
    p.eq_chunks += 1
    p.eq_strain = p.eq_chunks * settings.equilibrate / pieces
    return False


__all__ = ["EQUILIBRATE_CAP", "EQUILIBRATE_CHUNK", "EQUILIBRATE_MIN",
           "equilibrate_piece", "probe", "steady_state_possible", "verdict"]
