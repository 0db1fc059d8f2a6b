"""``EventDriven``: exact event-driven dynamics of hard bodies (DESIGN section 4).

``EventDriven().bind(scene, state)`` returns an ``EventDrivenEngine`` that owns the
compiled loop for the scene's component types and the arrays it works on (cells,
event calendar, per-body clocks). ``Simulation`` drives it; nothing here runs Python
per event.
"""

import math

import attrs
import numpy as np

from .._validate import positive
from ..collision_log import CollisionLog
from ..errors import InelasticCollapse, ParameterError
from . import event_loop as L
from ..shapes.base import EARLIEST_CONTACT_WORK_COLS, no_earliest_contact
from .base import CheckpointArrays, Integrator
from .body_records import body_records
from .event_records import EVENT_FIELDS, event_records
from .event_queue import event_queue_arrays
from ..codegen import specialised

OVERLAP_TOL = 1e-9  # relative to the interaction range: deeper overlaps are errors
MIN_CELLS = 3  # cells across the box in each direction, at least
REBASE_DRIFT = 0.5  # cells adjacent bands slide past each other per re-base period
# bodies from which the loop prefetches the next event's data (event_loop.py): with
# everything in cache it only costs (+30 % per collision at N = 1e3, +10 % at 1e4),
# at 3e4 it breaks even; it saves 27 % (1e5) and 33 % (1e6) for periodic disks, 8 % for
# sheared dumbbells at 1e5 (python -m granflow.bench.engine.prefetch_cost N case; docs/performance.md).
# From here on the event entries are also kept in one record per body (event_records.py)
PREFETCH_MIN_BODIES = 50_000
CHECKPOINT_ARRAYS = ("geo", "pos", "vel", "ang", "angv", "tloc", "cnt", "cell", "cmem",
                      "ccnt", "slot", "band_x0", "ev_t", "ev_j", "ev_cnt", "ev_ky", "cr_t",
                      "cr_kind", "lastc", "burst", "fs", "ic")


def loop_for(scene, record, prefetch=False):
    """The compiled event loop module for this scene's component types (``prefetch``:
    the variant that prefetches the next event's data, for large systems)."""
    shape, rule, boundary = scene.shape, scene.rule, scene.boundary
    sk, rk, bk = shape.kernels(), rule.kernels(), boundary.kernels()
    batched = getattr(sk, "earliest_contact", None)
    kernels = {"shape_time_to_contact": sk.time_to_contact, "shape_contact": sk.contact,
               "shape_gap": sk.gap, "rule_impulse": rk.impulse,
               "boundary_image": bk.image,
               "shape_earliest_contact": batched or no_earliest_contact}
    flags = {"SHEARED": boundary.sheared, "ROTATING": type(shape).rotating,
             "DISSIPATIVE": rule.dissipative, "RECORD": bool(record),
             "BATCHED": batched is not None, "PREFETCH": bool(prefetch)}
    return specialised("integrators/event_loop.py", kernels, flags)


@attrs.frozen
class EventDriven(Integrator):
    """Exact event-driven integrator.

    collapse_count: a body with more than this many consecutive collisions, each less
    than ``collapse_time`` (in units of range / velocity scale) after the previous,
    raises ``InelasticCollapse``. log_capacity: collisions buffered in compiled code
    before they are handed to Python.
    """

    collapse_count: int = attrs.field(default=100, converter=int)
    collapse_time: float = attrs.field(default=1e-10, converter=lambda x: positive(
        "collapse_time", x))
    log_capacity: int = attrs.field(default=1 << 16, converter=int)

    def bind(self, scene, state):
        return EventDrivenEngine(self, scene, state)

    def restore(self, scene, checkpoint):
        return EventDrivenEngine.restore(self, scene, checkpoint)

    def to_dict(self):
        return {"type": "EventDriven", "collapse_count": self.collapse_count,
                "collapse_time": self.collapse_time}


def cell_geometry(shape, boundary, box):
    """The engine's ``geo`` array [lx, ly, nx, ny, w, h, shear_rate, range].

    range = 2 bounding radii, the largest centre distance at contact; cells are at
    least that wide and tall, and there are at least 3 across (so that a cell's image
    of a partner is unambiguous). Raises ParameterError for a box under 3 ranges a side.
    """
    lx, ly = (float(v) for v in box)
    rng = 2.0 * shape.bounding_radius
    if min(lx, ly) < MIN_CELLS * rng:
        raise ParameterError(
            f"box {lx:.4g} x {ly:.4g} is too small for bodies of bounding radius "
            f"{shape.bounding_radius:.4g}: each side must be at least "
            f"{2 * MIN_CELLS} bounding radii ({MIN_CELLS * rng:.4g}); use more bodies or "
            "a lower area fraction")
    nx = max(MIN_CELLS, int(lx / (rng * (1.0 + 1e-9))))
    ny = max(MIN_CELLS, int(ly / (rng * (1.0 + 1e-9))))
    return np.array([lx, ly, nx, ny, lx / nx, ly / ny, boundary.shear_rate, rng])


def cell_capacity(shape, geo):
    """Most bodies whose centres of mass can lie in one cell without overlapping.

    Such a body lies inside the cell grown by its bounding radius R, a w x h rectangle
    with sides grown by 2 R and corners rounded (area (w + 2R)(h + 2R) - (4 - pi) R^2),
    so at most that area over the body's area of them fit; one more allows for the
    rounding-level overlaps an exact integrator leaves.
    """
    w, h, r = geo[4], geo[5], shape.bounding_radius
    grown = (w + 2.0 * r) * (h + 2.0 * r) - (4.0 - math.pi) * r * r
    return int(grown / shape.area) + 1


def cell_table(loop, pos, geo, band_x0, capacity):
    """Cell lists of bodies at ``pos``: (cell, cmem, ccnt, slot) with ``cmem`` of at
    least ``capacity`` columns, more if the positions need them (overlapping bodies)."""
    n = len(pos)
    ncells = int(geo[2]) * int(geo[3])
    cell = np.zeros(n, np.int64)
    ccnt = np.zeros(ncells, np.int64)
    slot = np.zeros(n, np.int64)
    while True:
        cmem = np.full((ncells, max(1, min(capacity, n))), -1, np.int64)
        most = loop.assign_cells(pos, cell, cmem, ccnt, slot, geo, band_x0)
        if most <= cmem.shape[1]:
            return cell, cmem, ccnt, slot
        capacity = most


def overlapping_pairs(loop, sp, bp, pos, ang, cell, cmem, ccnt, geo, band_x0, fs,
                      tol=None):
    """Sorted list of (i, j), i < j, overlapping by more than tol through any image."""
    tol = OVERLAP_TOL * geo[7] if tol is None else tol
    out = np.zeros((1024, 2), np.int64)
    while True:
        count = loop.overlapping_pairs(sp, bp, pos, ang, cell, cmem, ccnt, geo, band_x0,
                                       fs, tol, out)
        if count <= len(out):
            break
        out = np.zeros((2 * count, 2), np.int64)
    return sorted({(int(i), int(j)) for i, j in out[:count]})


def prepared_state(scene, state):
    """A validated copy of ``state`` with every body in the box [0, lx) x [0, ly) through
    the boundary's images and the shear offset in [0, lx) (0 without shear)."""
    state = state.copy()
    state.validate()
    boundary = scene.boundary
    state.shear_offset = float(state.shear_offset % state.box[0]) \
        if boundary.sheared else 0.0
    _wrap_into_box(state, boundary)
    return state


def _wrap_into_box(state, boundary):
    """Positions into [0, lx) x [0, ly), applying the boundary's image shifts."""
    lx, ly = state.box
    pos, vel = state.positions, state.velocities
    ky = np.floor(pos[:, 1] / ly)
    pos[:, 1] -= ky * ly
    top = pos[:, 1] >= ly  # rounding can land exactly on the upper side
    pos[top, 1] -= ly
    ky[top] += 1
    pos[pos[:, 1] < 0.0, 1] = 0.0
    pos[:, 0] -= ky * state.shear_offset
    vel[:, 0] -= ky * boundary.shear_rate * ly
    pos[:, 0] -= np.floor(pos[:, 0] / lx) * lx
    pos[pos[:, 0] >= lx, 0] -= lx
    pos[pos[:, 0] < 0.0, 0] = 0.0


class EventDrivenEngine(CheckpointArrays):
    """The arrays and compiled loop of one running event-driven system."""

    CHECKPOINT_ARRAYS = CHECKPOINT_ARRAYS

    def __init__(self, integrator, scene, state):
        state = prepared_state(scene, state)
        self._take_bodies(integrator, scene, state)
        shape, boundary = scene.shape, scene.boundary
        n = state.n
        self.geo = cell_geometry(shape, boundary, state.box)
        lx, ly, nx, ny, w, h, gamma, rng = self.geo
        self.sp = shape.params()
        self.rp = scene.rule.params()
        self.bp = boundary.params()
        self.pos, self.vel, self.ang, self.angv, self.tloc = body_records(
            self.pos, self.vel, self.ang, self.angv, np.zeros(n))
        self.cnt = np.zeros(n, np.int64)
        self.band_x0 = np.zeros(int(ny))
        self.ev_t = np.full(n, np.inf)
        self.ev_j = np.zeros(n, np.int64)
        self.ev_cnt = np.zeros(n, np.int64)
        self.ev_ky = np.zeros(n, np.int64)
        self.cr_t = np.full(n, np.inf)
        self.cr_kind = np.zeros(n, np.int64)
        self.queue, self.qoff = event_queue_arrays(n)
        self.lastc = np.full(n, -np.inf)
        self.burst = np.zeros(n, np.int64)
        peculiar = self.vel.copy()
        peculiar[:, 0] -= boundary.streaming_velocity(self.pos[:, 1], state.box)
        # speed scale of the bodies' surfaces: peculiar and rotational (omega R)
        spin = self.angv * shape.bounding_radius if type(shape).rotating else 0.0
        vscale = math.sqrt(float(np.mean(np.sum(peculiar ** 2, axis=1) + spin ** 2)))
        vscale = max(vscale, abs(gamma) * rng, 1e-300)
        if boundary.sheared:
            # adjacent bands slide half a cell per period: narrower search windows and
            # a shorter search horizon (event_loop.predict_collisions) against more
            # re-predictions; sheared dumbbells measured 10-20 % faster than with one cell
            period = REBASE_DRIFT * w / (abs(gamma) * h)
        else:
            period = 100.0 * rng / vscale
        self.fs = np.zeros(8)
        self.fs[L.F_OFFSET] = state.shear_offset
        self.fs[L.F_PERIOD] = period
        self.fs[L.F_REBASE] = period
        self.fs[L.F_COLLAPSE_DT] = integrator.collapse_time * rng / vscale
        self.ic = np.zeros(10, np.int64)
        self.ic[L.I_COLLAPSE_N] = integrator.collapse_count
        self.loops = {}
        self._scratch()
        loop = self._loop(record=False)
        self.cell, self.cmem, self.ccnt, self.slot = cell_table(
            loop, self.pos, self.geo, self.band_x0, cell_capacity(shape, self.geo))
        self._lay_out_events(n >= PREFETCH_MIN_BODIES)
        self._refuse_overlaps()
        loop.predict_all(0.0, self.sp, self.bp, self.pos, self.vel, self.ang, self.angv,
                         self.tloc, self.cnt, self.cell, self.cmem, self.ccnt, self.geo,
                         self.band_x0, self.fs, self.ev_t, self.ev_j, self.ev_cnt,
                         self.ev_ky, self.cr_t, self.cr_kind, self.queue, self.qoff,
                         self.cand, self.work)

    def _lay_out_events(self, records):
        """With ``records`` (systems that prefetch), the event arrays become views of
        one record per body (``event_records.py``) and the collision counters move into
        the body records' spare column (``body_records.py``); the values are kept."""
        if records:
            views = event_records(len(self.tloc),
                                  **{name: getattr(self, name) for name in EVENT_FIELDS})
            for name, view in views.items():
                setattr(self, name, view)
            self.pos, self.vel, self.ang, self.angv, self.tloc, self.cnt = body_records(
                self.pos, self.vel, self.ang, self.angv, self.tloc, self.cnt)

    def _scratch(self):
        """Scratch arrays of predict_collisions (candidate rows, batched search)."""
        self.cand = np.empty((L.N_CAND, L.CAND_COLS))
        self.work = np.empty((L.N_CAND, EARLIEST_CONTACT_WORK_COLS))

    def _loop(self, record):
        if record not in self.loops:
            self.loops[record] = loop_for(self.scene, record,
                                          prefetch=len(self.tloc) >= PREFETCH_MIN_BODIES)
        return self.loops[record]

    def overlapping_pairs(self, tol=None):
        """Sorted (i, j) pairs overlapping now by more than tol (default OVERLAP_TOL x
        range). Bodies are synchronised between calls of ``advance``."""
        return overlapping_pairs(self._loop(False), self.sp, self.bp, self.pos, self.ang,
                                 self.cell, self.cmem, self.ccnt, self.geo, self.band_x0,
                                 self.fs, tol)

    @property
    def counters(self):
        """Event counts since the engine was built."""
        ic = self.ic
        return {"collisions": int(ic[L.I_COLL]), "cell_crossings": int(ic[L.I_CROSS]),
                "stale": int(ic[L.I_STALE]), "grazing": int(ic[L.I_GRAZE]),
                "rebases": int(ic[L.I_REBASE]), "events": int(ic[L.I_EVENTS])}

    def advance(self, duration, record=True):
        """Advance by ``duration`` exactly; returns a CollisionLog (None if not record)."""
        duration = float(duration)
        if not math.isfinite(duration) or duration < 0.0:
            raise ParameterError(f"duration must be finite and >= 0, got {duration!r}")
        loop = self._loop(record)
        cap = self.integrator.log_capacity if record else 0
        buf = (np.zeros(cap), np.zeros(cap, np.int64), np.zeros(cap, np.int64),
               np.zeros((cap, 2)), np.zeros((cap, 2)), np.zeros((cap, 2)), np.zeros(cap))
        pieces = []
        e0 = self.fs[L.F_ELOST]
        self.fs[L.F_ELAPSED] = 0.0
        remaining = duration
        start = self.time
        while True:
            self.ic[L.I_LOG] = 0
            status = loop.run(remaining, self.sp, self.rp, self.bp, self.pos, self.vel,
                              self.ang, self.angv, self.tloc, self.cnt, self.cell,
                              self.cmem, self.ccnt, self.slot, self.geo, self.band_x0,
                              self.fs, self.ic, self.ev_t, self.ev_j, self.ev_cnt,
                              self.ev_ky, self.cr_t, self.cr_kind, self.queue, self.qoff,
                              self.lastc, self.burst, self.cand, self.work, *buf)
            if record:
                k = int(self.ic[L.I_LOG])
                piece = CollisionLog(*(a[:k].copy() for a in buf))
                piece.time += start
                pieces.append(piece)
            if status == 0:
                break
            if status == 2:
                # the loop stopped at the collapse with every body synchronised there
                self.time = start + self.fs[L.F_ELAPSED]
                self.energy_lost += self.fs[L.F_ELOST] - e0
                self._raise_collapse(start, CollisionLog.concatenate(pieces)
                                     if record else None)
            # log full: continue from where the loop stopped (its clock is F_T)
            remaining = duration - self.fs[L.F_ELAPSED]
        self.time = start + duration
        self.energy_lost += self.fs[L.F_ELOST] - e0
        return CollisionLog.concatenate(pieces) if record else None

    def _raise_collapse(self, start, log):
        i, j = int(self.ic[L.I_COLLAPSE_I]), int(self.ic[L.I_COLLAPSE_J])
        t = start + self.fs[L.F_T_COLLAPSE]
        involved = np.flatnonzero(self.burst >= min(10, self.integrator.collapse_count))
        involved = sorted(set(involved.tolist()) | {i, j})
        raise InelasticCollapse(
            f"inelastic collapse at t = {t:.10g}: bodies {involved[:20]} collided more "
            f"than {self.integrator.collapse_count} times in a row, each within "
            f"{self.fs[L.F_COLLAPSE_DT]:.3g} time units of the last (collision rate "
            "diverging). Use rule=granflow.TCModel(rule, contact_time=1e-6) (Luding & "
            "McNamara's TC model: collisions within contact_time of a body's last one "
            "are elastic), or raise the restitution e, or lower the area fraction.", time=t, particles=involved,
            collisions=int(self.burst[i]), log=log)

    @classmethod
    def restore(cls, integrator, scene, checkpoint):
        """An engine continuing from ``checkpoint()`` output (bit for bit the same as
        the original: calendar, cells and clocks are restored, not re-predicted)."""
        engine = cls._from_arrays(integrator, scene, checkpoint)
        engine.pos, engine.vel, engine.ang, engine.angv, engine.tloc = body_records(
            engine.pos, engine.vel, engine.ang, engine.angv, engine.tloc)
        engine._lay_out_events(len(engine.tloc) >= PREFETCH_MIN_BODIES)
        engine.sp = scene.shape.params()
        engine.rp = scene.rule.params()
        engine.bp = scene.boundary.params()
        if not np.array_equal(engine.geo, cell_geometry(scene.shape, scene.boundary,
                                                        engine.geo[:2])):
            raise ParameterError("the checkpoint was written for another scene (its cell "
                                 "geometry does not match this scene's shape and box)")
        engine.loops = {}
        engine._scratch()
        # the event queue is a function of the keys min(ev_t, cr_t): rebuilt, it is the
        # one the original held (so the event order, and the run, are the same)
        engine.queue, engine.qoff = event_queue_arrays(len(engine.tloc))
        engine._loop(False).build_queue(engine.queue, engine.qoff, engine.ev_t,
                                        engine.cr_t, len(engine.tloc))
        return engine
