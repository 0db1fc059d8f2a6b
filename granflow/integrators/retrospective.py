"""``Retrospective(dt)``: the paper's time-stepped hard-body integrator (DESIGN section 5).

Rebertus & Sando (1977), Allen, Frenkel & Talbot (1989), as the paper (section 2) uses
it: advance every body by dt as if alone, find the pairs that now overlap, solve for
each its contact time inside the step, treat in time order only the first collision of
each body (dropping secondary ones), rewind each pair to contact, collide, advance to the
step end; if an overlap remains, restart the step with dt halved, and let dt grow back
(doubling, up to the given dt) after ``grow_after`` successful steps in a row. The
compiled loop is ``retrospective_loop.py``, specialised per scene by
``granflow.codegen`` from the same ``Shape``, ``CollisionRule`` and ``Boundary``
kernels as ``EventDriven``.

It is approximate, and counts what it gets wrong (``engine.counters``):

* ``missed``: collisions that happened inside a step but were not executed, found
  afterwards as pairs whose free flights touched inside the step (``time_to_contact``)
  although they do not overlap at its end (they passed through or grazed). Counted
  only with ``diagnose=True`` (the default; it costs one more pair search per step);
* ``dropped``: secondary collisions (a second collision of a body in one step) removed
  from the list (if they mattered an overlap remains and the step is halved);
* ``overlap_steps`` / ``overlap_pairs`` / ``max_overlap``: accepted steps that left an
  overlap (without ``adaptive``, or at the smallest step dt / 2^max_halvings), how many
  pairs they left and the deepest overlap (length);
* ``no_root``: overlapping pairs whose contact the search did not find inside the step;
* ``audit_clipped``: audited steps in which bodies moved so far relative to each other
  that the search had to be clipped to half the box (missed collisions of pairs that
  end farther apart than that are not counted);
* ``steps``, ``attempts``, ``halvings``, ``collisions``, ``grazing`` (executed contacts
  found not approaching).
"""

import math

import attrs
import numpy as np

from .._validate import positive
from ..collision_log import CollisionLog
from ..errors import ParameterError
from ..codegen import specialised
from . import retrospective_loop as R
from .base import CheckpointArrays, Integrator
from .event_driven import OVERLAP_TOL, cell_geometry, prepared_state

CHECKPOINT_ARRAYS = ("geo", "pos", "vel", "ang", "angv", "lastc", "fs", "ic")


def loop_for(scene, record, diagnose):
    """The compiled retrospective loop module for this scene's component types."""
    shape, rule, boundary = scene.shape, scene.rule, scene.boundary
    sk, rk, bk = shape.kernels(), rule.kernels(), boundary.kernels()
    kernels = {"shape_time_to_contact": sk.time_to_contact, "shape_contact": sk.contact,
               "shape_gap": sk.gap, "rule_impulse": rk.impulse,
               "boundary_image": bk.image}
    flags = {"SHEARED": boundary.sheared, "ROTATING": type(shape).rotating,
             "DISSIPATIVE": rule.dissipative, "RECORD": bool(record),
             "DIAGNOSE": bool(diagnose)}
    return specialised("integrators/retrospective_loop.py", kernels, flags)


def _int_at_least(lowest):
    def checker(name):
        def convert(value):
            if isinstance(value, bool) or int(value) != value or value < lowest:
                raise ParameterError(f"{name} must be an integer >= {lowest}, got "
                                     f"{value!r}")
            return int(value)
        return convert
    return checker


_non_negative_int = _int_at_least(0)
_positive_int = _int_at_least(1)


@attrs.frozen
class Retrospective(Integrator):
    """Retrospective collision detection with time step ``dt`` (time units).

    adaptive: halve a step that leaves an overlap and retry (down to
    dt / 2^max_halvings), and double the step back towards dt after ``grow_after``
    accepted steps in a row; False keeps dt fixed and only counts the overlaps.
    grow_after: 2 by default. Measured (granflow/bench/engine/retrospective_grow_after.py, 013a13e)
    on 216 sheared dumbbells (L/D 1, e 0.8, dt 0.02 and 0.2, CPU time per unit strain):
    at area fraction 0.7, 1.06 s with 1 (every other attempt fails: 2.0 attempts per
    step), 0.95-1.00 s with 2 (1.42), 1.07 s with 4, 1.35-1.40 s with 8, 2.6 s with 64
    (the step stays small too long); at area fraction 0.3 the same order.
    diagnose: audit every step for missed collisions (``counters["missed"]``).
    log_capacity: collisions buffered in compiled code before they are handed to Python.
    """

    dt: float = attrs.field(converter=lambda x: positive(
        "dt", x, "The step of the retrospective integrator, in time units."))
    adaptive: bool = attrs.field(default=True, converter=bool)
    max_halvings: int = attrs.field(default=30, converter=_non_negative_int(
        "max_halvings"))
    diagnose: bool = attrs.field(default=True, converter=bool)
    grow_after: int = attrs.field(default=2, converter=_positive_int("grow_after"))
    log_capacity: int = attrs.field(default=1 << 16, converter=int)

    def bind(self, scene, state):
        return RetrospectiveEngine(self, scene, state)

    def restore(self, scene, checkpoint):
        return RetrospectiveEngine.restore(self, scene, checkpoint)

    def to_dict(self):
        return {"type": "Retrospective", "dt": self.dt, "adaptive": self.adaptive,
                "max_halvings": self.max_halvings, "diagnose": self.diagnose,
                "grow_after": self.grow_after}


class RetrospectiveEngine(CheckpointArrays):
    """The arrays and compiled loop of one system run by ``Retrospective``."""

    CHECKPOINT_ARRAYS = CHECKPOINT_ARRAYS

    def __init__(self, integrator, scene, state):
        state = prepared_state(scene, state)
        self._take_bodies(integrator, scene, state)
        shape, boundary = scene.shape, scene.boundary
        n = state.n
        cell_geometry(shape, boundary, state.box)  # refuses boxes under 3 ranges
        rng = 2.0 * shape.bounding_radius
        lx, ly = (float(v) for v in state.box)
        self.geo = np.array([lx, ly, rng, boundary.shear_rate, OVERLAP_TOL * rng])
        self.lastc = np.full(n, -np.inf)
        self.fs = np.zeros(8)
        self.fs[R.F_OFFSET] = state.shear_offset
        self.fs[R.F_DT] = integrator.dt
        self.fs[R.F_DT_USER] = integrator.dt
        self.fs[R.F_DT_MIN] = integrator.dt * 0.5 ** integrator.max_halvings
        self.ic = np.zeros(R.NCOUNT, np.int64)
        self.ic[R.I_ADAPTIVE] = int(integrator.adaptive)
        self.ic[R.I_GROW_AFTER] = integrator.grow_after
        self._setup(scene)
        self._refuse_overlaps()

    def _setup(self, scene):
        """Work arrays (not part of the checkpoint: rebuilt every step)."""
        n = len(self.pos)
        self.sp = scene.shape.params()
        self.rp = scene.rule.params()
        self.bp = scene.boundary.params()
        lx, ly, rng = self.geo[:3]
        cells = max(1, int(lx / (rng * (1.0 + 1e-9)))) * max(1, int(ly / (rng * (
            1.0 + 1e-9))))
        self.head = np.full(cells, -1, np.int64)
        self.nxt = np.full(n, -1, np.int64)
        self.pos0 = np.zeros((n, 2))
        self.vel0 = np.zeros((n, 2))
        self.ang0 = np.zeros(n)
        self.angv0 = np.zeros(n)
        self.tcol = np.full(n, np.inf)
        self.partner = np.full(n, -1, np.int64)
        self.dv = np.zeros((n, 2))
        self.dw = np.zeros(n)
        self.loops = {}

    def _loop(self, record):
        if record not in self.loops:
            self.loops[record] = loop_for(self.scene, record, self.integrator.diagnose)
        return self.loops[record]

    def overlapping_pairs(self, tol=None):
        """Sorted (i, j) pairs overlapping now by more than tol (default 1e-9 x range)."""
        tol = self.geo[R.G_TOL] if tol is None else float(tol)
        pi, pj, _ = self._loop(False).overlapping(self.sp, self.bp, self.pos, self.ang,
                                                  self.geo, self.fs[R.F_OFFSET],
                                                  self.head, self.nxt, tol)
        return sorted({(int(i), int(j)) for i, j in zip(pi, pj)})

    @property
    def dt(self):
        """The current (adaptive) step."""
        return float(self.fs[R.F_DT])

    @property
    def max_overlap(self):
        """Deepest overlap (length) left at the end of an accepted step."""
        return float(self.fs[R.F_MAXOV])

    @property
    def counters(self):
        """Counts since the engine was built (see the module docstring)."""
        ic = self.ic
        return {"collisions": int(ic[R.I_COLL]), "steps": int(ic[R.I_STEPS]),
                "attempts": int(ic[R.I_ATTEMPTS]), "halvings": int(ic[R.I_HALVINGS]),
                "dropped": int(ic[R.I_DROPPED]),
                "missed": int(ic[R.I_MISSED]) if self.integrator.diagnose else -1,
                "overlap_steps": int(ic[R.I_OVSTEPS]),
                "overlap_pairs": int(ic[R.I_OVPAIRS]),
                "at_smallest_step": int(ic[R.I_LIMIT]),
                "no_root": int(ic[R.I_NOROOT]), "grazing": int(ic[R.I_GRAZE]),
                "max_overlap": self.max_overlap,
                "audit_clipped": int(self.fs[R.F_SKIN_CUT])}

    def advance(self, duration, record=True):
        """Advance by ``duration`` exactly; returns a CollisionLog (None if not record)."""
        duration = float(duration)
        if not math.isfinite(duration) or duration < 0.0:
            raise ParameterError(f"duration must be finite and >= 0, got {duration!r}")
        loop = self._loop(record)
        cap = max(self.integrator.log_capacity, len(self.pos) + 2) if record else 0
        buf = (np.zeros(cap), np.zeros(cap, np.int64), np.zeros(cap, np.int64),
               np.zeros((cap, 2)), np.zeros((cap, 2)), np.zeros((cap, 2)), np.zeros(cap))
        pieces = []
        e0 = self.fs[R.F_ELOST]
        start = self.time
        done = 0.0
        while True:
            self.ic[R.I_LOG] = 0
            remaining = duration - done
            status = loop.run(remaining, self.sp, self.rp, self.bp, self.pos, self.vel,
                              self.ang, self.angv, self.pos0, self.vel0, self.ang0,
                              self.angv0, self.lastc, self.tcol, self.partner, self.dv,
                              self.dw, self.geo, self.fs, self.ic, self.head, self.nxt,
                              *buf)
            if record:
                k = int(self.ic[R.I_LOG])
                piece = CollisionLog(*(a[:k].copy() for a in buf))
                piece.time += start + done
                pieces.append(piece)
            if status == 0:
                break
            done += self.fs[R.F_T]
        self.time = start + duration
        self.energy_lost += self.fs[R.F_ELOST] - e0
        return CollisionLog.concatenate(pieces) if record else None

    @classmethod
    def restore(cls, integrator, scene, checkpoint):
        """An engine continuing bit for bit from ``checkpoint()`` output."""
        engine = cls._from_arrays(integrator, scene, checkpoint)
        if engine.geo[R.G_RANGE] != 2.0 * scene.shape.bounding_radius or \
                engine.geo[R.G_GAMMA] != scene.boundary.shear_rate:
            raise ParameterError("the checkpoint was written for another scene (its "
                                 "range or shear rate does not match this scene)")
        engine._setup(scene)
        return engine
