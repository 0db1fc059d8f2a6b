"""The event-driven loop, written once and specialised per component types.

This file is a template. ``granflow.codegen`` replaces the block between
the ``SPECIALISATION`` markers with imports of one scene's kernels and its compile-time
flags, writes the result to the kernel cache and imports it, so numba inlines the
kernels and removes the branches a scene does not need (DESIGN section 3). Left as it
is, the block below makes this file the disk / periodic / elastic / logging variant.

Algorithm (DESIGN section 4; times are relative to the start of the current call and
re-based, so they stay small):

* Free flight, lazy updates: body i moved at its own clock ``tloc[i]``; its position at
  t is pos + vel (t - tloc).
* One event per body in a 4-ary tournament tree ``queue`` (``event_queue.py``) keyed
  by min(ev_t, cr_t): ``ev_*`` is its best pair-collision candidate (time,
  partner, partner's counter when predicted, image row ky of the partner), ``cr_*`` its
  next cell crossing. A candidate whose partner's counter moved is stale: the body is
  fully re-predicted. After a crossing in x only the newly reachable column is scanned
  and the old candidate kept (the body's own trajectory did not change).
* Cells: ny horizontal bands of height h >= range, each cut into nx >= 3 cells of width
  w >= range (range = largest centre distance at contact). A partner found in a scanned
  cell is taken through that cell's image (not the minimum image, which can change
  before either body crosses a cell in small boxes). Under Lees-Edwards every band
  moves with the mean flow at its centre height, u_b = shear_rate ((b + 1/2) h - ly/2),
  so cell crossings are driven by the peculiar velocity only. Adjacent bands slide by
  shear_rate h per unit time; neighbour cells in the band above and below are taken for
  the whole drift until the next re-base (period REBASE_DRIFT w / (shear_rate h), a
  drift of half a cell), at which every body is re-predicted (without shear the period
  is 100 ranges over the speed scale, and bodies are re-predicted there too). A cell's
  members are one row of the table ``cmem`` (cells x capacity; ``ccnt`` members in
  each, ``slot`` the column of a body): a scan reads consecutive indices instead of
  chasing a linked list. The capacity is the number of bodies that fit in a cell
  without overlap (``cell_capacity``), so a row never overflows.
* Stable rule for rounding-level overlaps is in the shape kernels; a predicted contact
  that is found not approaching (g . n >= 0) exchanges no impulse.
* Inelastic collapse: a body with more than ``collapse_count`` consecutive collisions
  each less than ``collapse_dt`` after its previous one stops the loop (status 2).
* Prefetching (PREFETCH, systems much larger than the cache, where the loop waits on
  chains of dependent loads): the body of the next event is probably the calendar's
  runner-up now. Its record, entries and calendar path are prefetched when an event
  starts; its partner's and the member rows of the cells it will scan once this
  event's predictions begin (the entries have arrived); the records of those members,
  and the rows of its partner's cells, when it comes up, and the records of the
  partner's cell members once its own prediction is done. If its event is a crossing,
  the cells are those around the cell it enters. Only loads are hinted: trajectories
  are bit for bit those without it (granflow/bench/engine/prefetch_cost.py). Such systems also keep
  their event entries in one record per body (event_records.py).

Return status of ``run``: 0 reached t_stop, 1 collision log full, 2 collapse.
"""

import functools
import math

import numba as nb

from granflow.integrators.collision import execute_collision, log_collision
from granflow.integrators.event_queue import (queue_build, queue_path_lines, queue_root,
                                              queue_runner_up, queue_update)
from granflow.integrators.periodic_index import (image_multiple, nearest_image,
                                                  neighbour_band, wrap_index)
from granflow.integrators.prefetch import prefetch

# --- SPECIALISATION BEGIN ---
from granflow.shapes.disk import disk_time_to_contact as shape_time_to_contact
from granflow.shapes.disk import disk_contact as shape_contact
from granflow.shapes.disk import disk_gap as shape_gap
from granflow.rules.normal_restitution import normal_restitution_impulse as rule_impulse
from granflow.boundaries.periodic import periodic_image as boundary_image
from granflow.shapes.base import no_earliest_contact as shape_earliest_contact

BATCHED = False
SHEARED = False
ROTATING = False
DISSIPATIVE = False
RECORD = True
PREFETCH = False
# --- SPECIALISATION END ---

# Every function of the loop is compiled without numba's reference counting: with it,
# each call of a function that is not inlined increments and decrements the count of
# every array argument atomically (predict_collisions takes about 20 arrays; without
# it a collision of disks costs 1.08 instead of 1.48 us). The loop therefore allocates
# nothing; its scratch arrays ``cand`` and ``work`` come from the engine.
jit = functools.partial(nb.njit, cache=True, _nrt=False)

INF = math.inf
CELL_MARGIN = 1e-9  # extra reach (in cells) of the windows searched in sliding bands
SCAN_ALL = 0
SCAN_RIGHT = 1
SCAN_LEFT = 2
QUEUE_PREFETCH_LEVELS = 6  # calendar levels above the leaves prefetched (the rest stay cached)
N_CAND = 64  # rows of the candidate buffer of predict_collisions (more are searched at once)
CAND_COLS = 9

# indices into the float scalars array ``fs``
F_T = 0            # current time
F_OFFSET = 1       # shear offset at t = 0 (not wrapped during a call)
F_REBASE = 2       # next re-base time
F_ELAPSED = 3      # time re-based away since the call started
F_ELOST = 4        # energy lost in collisions during the call
F_PERIOD = 5       # re-base period
F_COLLAPSE_DT = 6  # collapse detection interval
F_T_COLLAPSE = 7   # time at which collapse was detected (absolute in the call)
# indices into the integer counters array ``ic``
I_COLL = 0         # collisions with an impulse
I_CROSS = 1        # cell crossings
I_STALE = 2        # stale candidates re-predicted
I_GRAZE = 3        # predicted contacts found not approaching (no impulse)
I_LOG = 4          # entries in the collision log
I_REBASE = 5       # re-bases
I_COLLAPSE_N = 6   # collapse detection count threshold
I_COLLAPSE_I = 7   # body that triggered the collapse
I_COLLAPSE_J = 8   # its last partner
I_EVENTS = 9       # events processed (all kinds)


@jit(inline="always")
def band_frame(geo, band_x0, b, t):
    """Lab-frame x of the left edge of cell 0 of band b at time t (not wrapped)."""
    if SHEARED:
        return band_x0[b] + geo[6] * ((b + 0.5) * geo[5] - 0.5 * geo[1]) * t
    return 0.0


@jit(inline="always")
def band_shift(geo, band_x0, fs, b, bb, ky, t):
    """Lab x of band b's frame minus that of image row ky of band bb, in cells, at t."""
    offset = fs[F_OFFSET] + geo[6] * geo[1] * t
    return (band_frame(geo, band_x0, b, t) - band_frame(geo, band_x0, bb, t)
            - ky * offset) / geo[4]


@jit
def sliding_cells(geo, band_x0, fs, a, b, bb, ky, t, t_end):
    """First and last cell (unwrapped indices) of band bb, image row ky, that can come
    within reach of cell a of band b at some time in [t, t_end].

    Cells c of width w >= range can hold a partner of a body of cell a iff
    F + a - 2 < c < F + a + 2, F = band_shift, which moves linearly in time; both ends
    are evaluated directly (not one from the other) so every scan in a period sees the
    same end value, and widened by CELL_MARGIN against rounding at integer F.
    """
    f0 = band_shift(geo, band_x0, fs, b, bb, ky, t)
    f1 = band_shift(geo, band_x0, fs, b, bb, ky, t_end)
    fmin = f0 if f0 < f1 else f1
    fmax = f1 if f0 < f1 else f0
    return (int(math.floor(a - 2 + fmin - CELL_MARGIN)) + 1,
            int(math.ceil(a + 2 + fmax + CELL_MARGIN)) - 1)


@jit(inline="always")
def stencil_columns(geo, band_x0, fs, a, b, bb, ky, db, t):
    """First and last cell (unwrapped) of band bb (db = -1, 0, 1 bands from b, seen
    through image row ky) that the full prediction of a body in cell a of band b at
    time t scans: a - 1 .. a + 1, or in a sliding band its window up to the re-base."""
    if SHEARED and db != 0:
        return sliding_cells(geo, band_x0, fs, a, b, bb, ky, t, fs[F_REBASE])
    return a - 1, a + 1


@jit
def sync_body(i, t, pos, vel, ang, angv, tloc, geo):
    """Move body i along its free flight to time t and wrap x into [0, lx)."""
    dt = t - tloc[i]
    x = pos[i, 0] + vel[i, 0] * dt
    lx = geo[0]
    if x >= lx or x < 0.0:
        x -= lx * math.floor(x / lx)
        if x >= lx:
            x -= lx
    pos[i, 0] = x
    pos[i, 1] += vel[i, 1] * dt
    if ROTATING:
        ang[i] += angv[i] * dt
    tloc[i] = t


@jit
def cell_insert(i, c, cmem, ccnt, slot, cell):
    """Append body i to cell c's row of the member table ``cmem`` (cells x capacity)."""
    k = ccnt[c]
    if k >= cmem.shape[1]:
        raise RuntimeError("granflow: a cell holds more bodies than fit in it without "
                           "overlap (cell capacity exceeded); this is a bug, please report")
    cmem[c, k] = i
    ccnt[c] = k + 1
    slot[i] = k
    cell[i] = c


@jit
def cell_remove(i, cmem, ccnt, slot, cell):
    """Remove body i from its cell: the cell's last member takes its slot."""
    c = cell[i]
    last = ccnt[c] - 1
    moved = cmem[c, last]
    k = slot[i]
    cmem[c, k] = moved
    slot[moved] = k
    ccnt[c] = last


@jit
def x_cell_of(x, b, t, geo, band_x0):
    """Index of the cell of band b containing lab x at time t."""
    lx = geo[0]
    nx = int(geo[2])
    xi = x - band_frame(geo, band_x0, b, t)
    xi -= lx * math.floor(xi / lx)
    a = int(xi / geo[4])
    if a >= nx:
        a = nx - 1
    if a < 0:
        a = 0
    return a


@jit
def predict_crossing(i, t, pos, vel, tloc, cell, geo, band_x0, cr_t, cr_kind):
    """Next time body i leaves its cell, and through which side (0 x+, 1 x-, 2 y+, 3 y-)."""
    lx = geo[0]
    nx = int(geo[2])
    w = geo[4]
    h = geo[5]
    c = cell[i]
    b = c // nx
    a = c - b * nx
    dt = t - tloc[i]
    x = pos[i, 0] + vel[i, 0] * dt
    y = pos[i, 1] + vel[i, 1] * dt
    best = INF
    kind = 0
    vy = vel[i, 1]
    if vy > 0.0:
        best = ((b + 1) * h - y) / vy
        kind = 2
    elif vy < 0.0:
        best = (b * h - y) / vy
        kind = 3
    vrel = vel[i, 0]
    if SHEARED:
        vrel -= geo[6] * ((b + 0.5) * h - 0.5 * geo[1])
    if nx > 1:
        # position in the cell, taken about the cell's middle so that it is unambiguous
        # even when the cell is half the box (nx = 2)
        delta = nearest_image(x - band_frame(geo, band_x0, b, t) - (a + 0.5) * w, lx) \
            + 0.5 * w
        if vrel > 0.0:
            tx = (w - delta) / vrel
            if tx < best:
                best = tx
                kind = 0
        elif vrel < 0.0:
            tx = -delta / vrel
            if tx < best:
                best = tx
                kind = 1
    if best < 0.0:
        best = 0.0
    cr_t[i] = t + best
    cr_kind[i] = kind


@jit(inline="always")
def keep_earlier(i, t, sp, rx, ry, vx, vy, thi, wi, thj, wj, j, ky, cnt, best, ev_j, ev_cnt,
                 ev_ky):
    """Search the pair (i, j) up to the candidate time ``best``; if it touches earlier,
    make j (seen through image row ky) the candidate of i. Returns the new best."""
    dt = shape_time_to_contact(sp, sp, rx, ry, vx, vy, thi, wi, thj, wj, best - t)
    if t + dt < best:
        ev_j[i] = j
        ev_cnt[i] = cnt[j]
        ev_ky[i] = ky
        return t + dt
    return best


@jit
def predict_collisions(i, t, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt,
                       geo, band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, columns, cand, work):
    """Scan the neighbour cells of body i and keep its earliest collision candidate.

    Starts from the current candidate ev_t[i] (set it to inf for a full re-prediction).
    The search ends at the end of the re-base period, fs[F_REBASE]: every body is
    re-predicted there, so no later contact is ever executed. That bounds every search
    (rotating bodies at exactly zero relative velocity that never touch would otherwise
    be searched forever) and, under shear, where the period is short, makes a full
    prediction of dumbbells about 8 % cheaper.
    ``columns``: SCAN_ALL, or after a crossing in x only the column that has just come
    into reach (SCAN_RIGHT after x+, SCAN_LEFT after x-). That suffices: the window
    searched in a sliding band only shrinks as time goes on (it ends at the re-base),
    so the cells scanned before the crossing still cover the rest of the stencil.

    Rotating shapes: each neighbour whose bounding circle comes within range before the
    current candidate (at t + t_in) goes into ``cand`` (rows [t_in, rx, ry, vx, vy,
    th_j, w_j, j, ky], up to len(cand) of them, further ones are searched at once); one
    within range now gets t_in = r^2 - range^2 (- range^2 if approaching) < 0, so those
    come first, approaching and near ones before the others. They are then searched in
    order of t_in, each up to the earliest contact found so far, until t_in passes it
    (no later one can touch earlier; max(t_in, 0) is a lower bound of the contact time).
    A shape with an ``earliest_contact`` kernel (BATCHED) searches all rows at once,
    best first (``work``: its scratch, N_CAND x EARLIEST_CONTACT_WORK_COLS).
    Non-rotating shapes: the kernel is that bounding test itself.
    """
    lx = geo[0]
    ly = geo[1]
    nx = int(geo[2])
    ny = int(geo[3])
    rng = geo[7]
    c = cell[i]
    b = c // nx
    a = c - b * nx
    dti = t - tloc[i]
    xi = pos[i, 0] + vel[i, 0] * dti
    yi = pos[i, 1] + vel[i, 1] * dti
    thi = 0.0
    wi = 0.0
    if ROTATING:
        thi = ang[i] + angv[i] * dti
        wi = angv[i]
    offset = fs[F_OFFSET]
    if SHEARED:
        offset += geo[6] * ly * t
    limit = ev_t[i]
    if fs[F_REBASE] < limit:
        limit = fs[F_REBASE]
    best = limit
    n_cand = 0
    for db in range(-1, 2):
        bb, ky = neighbour_band(b, db, ny)
        c_lo, c_hi = stencil_columns(geo, band_x0, fs, a, b, bb, ky, db, t)
        if columns == SCAN_RIGHT:
            c_lo = c_hi
        elif columns == SCAN_LEFT:
            c_hi = c_lo
        sx, sy, svx = boundary_image(bp, lx, ly, offset, ky)
        w = geo[4]
        # every cc is visited: in a small box a cell can come twice, as two images
        for cc in range(c_lo, c_hi + 1):
            ca = wrap_index(cc, nx)
            # the image of the partners in this cell is the one of the cell (cc unwrapped):
            # their x separation lies within one cell width of the cells' centre distance
            expect = (band_frame(geo, band_x0, b, t) + (a + 0.5) * w) - (
                band_frame(geo, band_x0, bb, t) + (cc + 0.5) * w + sx)
            cj = bb * nx + ca
            for member in range(ccnt[cj]):
                j = cmem[cj, member]
                if j != i or ky != 0 or cc != a:
                    dtj = t - tloc[j]
                    rx = xi - (pos[j, 0] + vel[j, 0] * dtj + sx)
                    rx -= image_multiple(rx - expect, lx)
                    ry = yi - (pos[j, 1] + vel[j, 1] * dtj + sy)
                    vx = vel[i, 0] - vel[j, 0] - svx
                    vy = vel[i, 1] - vel[j, 1]
                    if ROTATING:
                        # bounding circles: the time t_in they come within range, or if
                        # they are within range now a negative order key (approaching
                        # ones first, then the nearer)
                        r2 = rx * rx + ry * ry
                        rv = rx * vx + ry * vy
                        if r2 > rng * rng:
                            t_in = INF
                            if rv < 0.0:
                                disc = rv * rv - (vx * vx + vy * vy) * (r2 - rng * rng)
                                if disc >= 0.0:
                                    t_in = (r2 - rng * rng) / (-rv + math.sqrt(disc))
                        else:
                            t_in = r2 - rng * rng - (rng * rng if rv < 0.0 else 0.0)
                        if t_in < INF and t_in <= best - t:
                            thj = ang[j] + angv[j] * dtj
                            if n_cand < len(cand):
                                row = cand[n_cand]
                                row[0] = t_in
                                row[1] = rx
                                row[2] = ry
                                row[3] = vx
                                row[4] = vy
                                row[5] = thj
                                row[6] = angv[j]
                                row[7] = j
                                row[8] = ky
                                n_cand += 1
                            else:
                                best = keep_earlier(i, t, sp, rx, ry, vx, vy, thi, wi, thj,
                                                    angv[j], j, ky, cnt, best, ev_j, ev_cnt,
                                                    ev_ky)
                    else:
                        best = keep_earlier(i, t, sp, rx, ry, vx, vy, thi, wi, 0.0, 0.0, j,
                                            ky, cnt, best, ev_j, ev_cnt, ev_ky)
    if ROTATING and BATCHED and n_cand > 0:
        k, dt = shape_earliest_contact(sp, sp, thi, wi, cand, n_cand, best - t, work)
        if k >= 0 and t + dt < best:
            j = int(cand[k, 7])
            ev_j[i] = j
            ev_cnt[i] = cnt[j]
            ev_ky[i] = int(cand[k, 8])
            best = t + dt
    elif ROTATING:
        while n_cand > 0:
            k = 0
            for q in range(1, n_cand):
                if cand[q, 0] < cand[k, 0]:
                    k = q
            row = cand[k]
            if row[0] > best - t:
                break
            best = keep_earlier(i, t, sp, row[1], row[2], row[3], row[4], thi, wi, row[5],
                                row[6], int(row[7]), int(row[8]), cnt, best, ev_j, ev_cnt,
                                ev_ky)
            n_cand -= 1
            for col in range(CAND_COLS):
                cand[k, col] = cand[n_cand, col]
    if best < limit:  # else the old candidate stands (or none: inf)
        ev_t[i] = best


@jit
def collide(i, t, sp, rp, bp, pos, vel, ang, angv, tloc, cnt, geo, fs, ic, ev_j, ev_ky,
            lastc, burst, log_t, log_i, log_j, log_p, log_r, log_c, log_e):
    """Execute the predicted collision of body i with its candidate partner at time t.

    Returns True if the collapse threshold was crossed.
    """
    j = ev_j[i]
    ky = ev_ky[i]
    lx = geo[0]
    ly = geo[1]
    sync_body(i, t, pos, vel, ang, angv, tloc, geo)
    sync_body(j, t, pos, vel, ang, angv, tloc, geo)
    offset = fs[F_OFFSET]
    if SHEARED:
        offset += geo[6] * ly * t
    sx, sy, svx = boundary_image(bp, lx, ly, offset, ky)
    rx = pos[i, 0] - pos[j, 0] - sx
    rx -= lx * math.floor(rx / lx + 0.5)
    ry = pos[i, 1] - pos[j, 1] - sy
    thi = 0.0
    thj = 0.0
    wi = 0.0
    wj = 0.0
    if ROTATING:
        thi = ang[i]
        thj = ang[j]
        wi = angv[i]
        wj = angv[j]
    gx = vel[i, 0] - vel[j, 0] - svx
    gy = vel[i, 1] - vel[j, 1]
    hit = execute_collision(shape_contact, rule_impulse, ROTATING, DISSIPATIVE, sp, rp, rx,
                            ry, gx, gy, thi, wi, thj, wj, t - lastc[i], t - lastc[j])
    cnt[i] += 1
    cnt[j] += 1
    if not hit.approaching:
        ic[I_GRAZE] += 1
    else:
        vel[i, 0] += hit.dvx
        vel[i, 1] += hit.dvy
        vel[j, 0] -= hit.dvx
        vel[j, 1] -= hit.dvy
        if ROTATING:
            angv[i] += hit.dwi
            angv[j] += hit.dwj
        if DISSIPATIVE:
            fs[F_ELOST] += hit.energy_lost
        ic[I_COLL] += 1
        if RECORD:
            k = ic[I_LOG]
            log_collision(k, fs[F_ELAPSED] + t, i, j, hit.px, hit.py, rx, ry, hit.cax,
                          hit.cay, hit.energy_lost, log_t, log_i, log_j, log_p, log_r,
                          log_c, log_e)
            ic[I_LOG] = k + 1
    collapsed = False
    for b in (i, j):
        if t - lastc[b] < fs[F_COLLAPSE_DT]:
            burst[b] += 1
            if burst[b] > ic[I_COLLAPSE_N]:
                collapsed = True
        else:
            burst[b] = 0
        lastc[b] = t
    if collapsed:
        ic[I_COLLAPSE_I] = i
        ic[I_COLLAPSE_J] = j
        fs[F_T_COLLAPSE] = fs[F_ELAPSED] + t
    return collapsed


@jit
def cross(i, t, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, slot, geo, band_x0, fs,
          ev_t, cr_kind):
    """Move body i into the neighbouring cell through the side it is crossing.

    Crossing the top or bottom of the box applies the boundary's wrap (x shifted by
    the shear offset, v_x by the image velocity); the body's counter then moves, so
    candidates that saw it through the old image row become stale.
    """
    lx = geo[0]
    ly = geo[1]
    nx = int(geo[2])
    ny = int(geo[3])
    sync_body(i, t, pos, vel, ang, angv, tloc, geo)
    c = cell[i]
    b = c // nx
    a = c - b * nx
    kind = cr_kind[i]
    cell_remove(i, cmem, ccnt, slot, cell)
    if kind == 0:
        a = a + 1 if a + 1 < nx else 0
    elif kind == 1:
        a = a - 1 if a > 0 else nx - 1
    else:
        b += 1 if kind == 2 else -1
        ky = 0
        if b >= ny:
            b = 0
            ky = 1
        elif b < 0:
            b = ny - 1
            ky = -1
        if ky != 0:
            pos[i, 1] -= ky * ly
            if SHEARED:
                offset = fs[F_OFFSET] + geo[6] * ly * t
                x = pos[i, 0] - ky * offset
                x -= lx * math.floor(x / lx)
                if x >= lx:
                    x -= lx
                pos[i, 0] = x
                vel[i, 0] -= ky * geo[6] * ly
            cnt[i] += 1
            ev_t[i] = INF
        if SHEARED:
            a = x_cell_of(pos[i, 0], b, t, geo, band_x0)
    cell_insert(i, b * nx + a, cmem, ccnt, slot, cell)


@jit
def predict_all(t, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, geo, band_x0,
                fs, ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff, cand, work):
    """Full prediction for every body, then rebuild the event queue (``cand``,
    ``work``: scratch of ``predict_collisions``)."""
    n = len(tloc)
    for i in range(n):
        ev_t[i] = INF
    for i in range(n):
        predict_crossing(i, t, pos, vel, tloc, cell, geo, band_x0, cr_t, cr_kind)
        predict_collisions(i, t, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt,
                           geo, band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, SCAN_ALL, cand, work)
    queue_build(queue, qoff, ev_t, cr_t, n)


@jit
def build_queue(queue, qoff, ev_t, cr_t, n):
    """The event queue of the bodies' current keys (e.g. after restoring a checkpoint)."""
    queue_build(queue, qoff, ev_t, cr_t, n)


@jit
def assign_cells(pos, cell, cmem, ccnt, slot, geo, band_x0):
    """Put every body (positions at t = 0, y in [0, ly)) into its cell.

    Returns the largest number of bodies in one cell; if that exceeds the capacity
    (columns of ``cmem``) nothing is inserted and the caller must enlarge ``cmem``.
    """
    nx = int(geo[2])
    ny = int(geo[3])
    h = geo[5]
    for c in range(len(ccnt)):
        ccnt[c] = 0
    for i in range(len(cell)):
        b = int(pos[i, 1] / h)
        if b >= ny:
            b = ny - 1
        if b < 0:
            b = 0
        cell[i] = b * nx + x_cell_of(pos[i, 0], b, 0.0, geo, band_x0)
        ccnt[cell[i]] += 1
    most = 0
    for c in range(len(ccnt)):
        most = max(most, ccnt[c])
        ccnt[c] = 0
    if most > cmem.shape[1]:
        return most
    for i in range(len(cell)):
        cell_insert(i, cell[i], cmem, ccnt, slot, cell)
    return most


@jit
def overlapping_pairs(sp, bp, pos, ang, cell, cmem, ccnt, geo, band_x0, fs, tol, out):
    """Pairs (i < j, any image) whose signed gap is below -tol, at t = 0.

    Writes up to len(out) pairs into out and returns how many there are in all.
    """
    lx = geo[0]
    ly = geo[1]
    nx = int(geo[2])
    ny = int(geo[3])
    count = 0
    for i in range(len(cell)):
        b = cell[i] // nx
        a = cell[i] - b * nx
        for db in range(-1, 2):
            bb, ky = neighbour_band(b, db, ny)
            c_lo = a - 1
            c_hi = a + 1
            if SHEARED and db != 0:
                c_lo, c_hi = sliding_cells(geo, band_x0, fs, a, b, bb, ky, 0.0, 0.0)
            ncell = c_hi - c_lo + 1
            if ncell > nx:
                ncell = nx
            sx, sy, svx = boundary_image(bp, lx, ly, fs[F_OFFSET], ky)
            for cc in range(c_lo, c_lo + ncell):
                ca = bb * nx + wrap_index(cc, nx)
                for member in range(ccnt[ca]):
                    j = cmem[ca, member]
                    if j > i:
                        rx = pos[i, 0] - pos[j, 0] - sx
                        rx -= lx * math.floor(rx / lx + 0.5)
                        ry = pos[i, 1] - pos[j, 1] - sy
                        if shape_gap(sp, sp, rx, ry, ang[i], ang[j]) < -tol:
                            if count < len(out):
                                out[count, 0] = i
                                out[count, 1] = j
                            count += 1
    return count


@jit
def rebase(t0, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, geo, band_x0, fs,
           ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff, lastc, cand, work):
    """Move every body to t0 and make t0 the new zero of time (precision for long runs).

    The band frames and the shear offset advance to t0. If the re-base period ends at
    t0, the next one starts and every body is re-predicted (searches end at the period's
    end; under shear the cells searched in sliding bands cover one period). Keys shift
    uniformly, which leaves the event queue valid.
    """
    n = len(tloc)
    lx = geo[0]
    for i in range(n):
        sync_body(i, t0, pos, vel, ang, angv, tloc, geo)
        tloc[i] = 0.0
        ev_t[i] -= t0
        cr_t[i] -= t0
        lastc[i] -= t0
    for k in range(len(queue)):
        queue[k, 0] -= t0
    if SHEARED:
        for b in range(len(band_x0)):
            x0 = band_frame(geo, band_x0, b, t0)
            band_x0[b] = x0 - lx * math.floor(x0 / lx)
        off = fs[F_OFFSET] + geo[6] * geo[1] * t0
        fs[F_OFFSET] = off - lx * math.floor(off / lx)
    fs[F_ELAPSED] += t0
    fs[F_REBASE] -= t0
    if fs[F_REBASE] <= 0.0:
        fs[F_REBASE] = fs[F_PERIOD]
        predict_all(0.0, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, geo,
                    band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff,
                    cand, work)


@jit(inline="always")
def prefetch_calendar_path(r, queue, qoff):
    """Prefetch the calendar entries ``queue_update(r)`` reads below the top levels
    (which stay in cache), from r's own leaf (level 1's line) up."""
    for level in range(1, min(len(qoff) - 1, QUEUE_PREFETCH_LEVELS + 1)):
        prefetch(queue, queue_path_lines(qoff, r, level))


@jit(inline="always")
def prefetch_entries(r, pos, cell, ev_t, ev_j, ev_cnt, cr_t, cr_kind, lastc, queue, qoff):
    """Prefetch stage 1 for body r: its record, event entries and calendar path (with
    event records, event_records.py, the entries are two lines, ``lastc`` the second:
    the rest hit them; the partner's second line is not worth it, docs/performance.md)."""
    prefetch(pos, r)
    prefetch(cell, r)
    prefetch(ev_t, r)
    prefetch(ev_j, r)
    prefetch(ev_cnt, r)
    prefetch(cr_t, r)
    prefetch(cr_kind, r)
    prefetch(lastc, r)
    prefetch_calendar_path(r, queue, qoff)


@jit(inline="always")
def next_cell(r, cell, geo, ev_t, cr_t, cr_kind):
    """The cell body r scans from at its next event: its cell, or if that event is a
    crossing the cell it enters (under shear a y crossing can also move it one column;
    then a neighbour of that cell: only a prefetch hint depends on it)."""
    c = cell[r]
    if cr_t[r] > ev_t[r]:
        return c
    nx = int(geo[2])
    ny = int(geo[3])
    b = c // nx
    a = c - b * nx
    kind = cr_kind[r]
    if kind == 0:
        a = wrap_index(a + 1, nx)
    elif kind == 1:
        a = wrap_index(a - 1, nx)
    else:
        b = wrap_index(b + (1 if kind == 2 else -1), ny)
    return b * nx + a


@jit(inline="always")
def prefetch_stencil(c, t, pos, cmem, ccnt, geo, band_x0, fs, members):
    """Prefetch the member rows of the cells a full prediction from cell c at time t
    (or later in the re-base period) scans, or with ``members`` (the rows arrived) the
    records of their members."""
    nx = int(geo[2])
    ny = int(geo[3])
    b = c // nx
    a = c - b * nx
    for db in range(-1, 2):
        bb, ky = neighbour_band(b, db, ny)
        c_lo, c_hi = stencil_columns(geo, band_x0, fs, a, b, bb, ky, db, t)
        for cc in range(c_lo, c_hi + 1):
            cj = bb * nx + wrap_index(cc, nx)
            if members:
                for member in range(ccnt[cj]):
                    prefetch(pos, cmem[cj, member])
            else:
                prefetch(cmem, cj)
                prefetch(ccnt, cj)


@jit(inline="always")
def prefetch_cells(r, t, pos, cnt, cell, cmem, ccnt, geo, band_x0, fs, ev_t, ev_j, cr_t,
                   cr_kind, queue, qoff):
    """Prefetch stage 2 for body r (stage 1 arrived): its candidate partner's record,
    counter, cell and calendar path, and the member rows of the stencil r will scan."""
    j = ev_j[r]
    prefetch(pos, j)
    prefetch(cnt, j)
    prefetch(cell, j)
    prefetch_calendar_path(j, queue, qoff)
    prefetch_stencil(next_cell(r, cell, geo, ev_t, cr_t, cr_kind), t, pos, cmem, ccnt, geo,
                     band_x0, fs, False)


@jit
def run(t_stop, sp, rp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, slot, geo,
        band_x0, fs, ic, ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff, lastc, burst,
        cand, work, log_t, log_i, log_j, log_p, log_r, log_c, log_e):
    """Process events until t_stop (then every body is synchronised and time re-based to
    t_stop), until the collision log is full, or until collapse. Returns the status."""
    log_cap = len(log_t)
    while True:
        if RECORD and ic[I_LOG] >= log_cap:
            return 1
        i, te = queue_root(queue, qoff)
        if PREFETCH:
            # stage 3 for this event's body, and the cell rows of its partner's stencil
            prefetch_stencil(next_cell(i, cell, geo, ev_t, cr_t, cr_kind), te, pos, cmem,
                             ccnt, geo, band_x0, fs, True)
            prefetch_stencil(cell[ev_j[i]], te, pos, cmem, ccnt, geo, band_x0, fs, False)
        t_rb = fs[F_REBASE]
        if t_rb < te and t_rb < t_stop:
            rebase(t_rb, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, geo,
                   band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff, lastc,
                   cand, work)
            t_stop -= t_rb
            ic[I_REBASE] += 1
            continue
        if te > t_stop:
            break
        fs[F_T] = te
        ic[I_EVENTS] += 1
        nxt = -1
        if PREFETCH:
            nxt = queue_runner_up(queue, qoff)
            if nxt >= 0:
                prefetch_entries(nxt, pos, cell, ev_t, ev_j, ev_cnt, cr_t, cr_kind, lastc,
                                 queue, qoff)
        if cr_t[i] <= ev_t[i]:
            ic[I_CROSS] += 1
            kind = cr_kind[i]
            cross(i, te, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, slot, geo,
                  band_x0, fs, ev_t, cr_kind)
            columns = SCAN_RIGHT if kind == 0 else (SCAN_LEFT if kind == 1 else SCAN_ALL)
            predict_crossing(i, te, pos, vel, tloc, cell, geo, band_x0, cr_t, cr_kind)
            if PREFETCH and nxt >= 0:
                prefetch_cells(nxt, te, pos, cnt, cell, cmem, ccnt, geo, band_x0, fs, ev_t,
                               ev_j, cr_t, cr_kind, queue, qoff)
            predict_collisions(i, te, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem,
                               ccnt, geo, band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, columns,
                               cand, work)
            queue_update(queue, qoff, ev_t, cr_t, i)
            continue
        j = ev_j[i]
        if cnt[j] != ev_cnt[i]:
            ic[I_STALE] += 1
            ev_t[i] = INF
            if PREFETCH and nxt >= 0:
                prefetch_cells(nxt, te, pos, cnt, cell, cmem, ccnt, geo, band_x0, fs, ev_t,
                               ev_j, cr_t, cr_kind, queue, qoff)
            predict_collisions(i, te, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem,
                               ccnt, geo, band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, SCAN_ALL,
                               cand, work)
            queue_update(queue, qoff, ev_t, cr_t, i)
            continue
        collapsed = collide(i, te, sp, rp, bp, pos, vel, ang, angv, tloc, cnt, geo, fs,
                            ic, ev_j, ev_ky, lastc, burst, log_t, log_i, log_j, log_p,
                            log_r, log_c, log_e)
        for b in (i, j):
            ev_t[b] = INF
            predict_crossing(b, te, pos, vel, tloc, cell, geo, band_x0, cr_t, cr_kind)
        if PREFETCH and nxt >= 0:
            prefetch_cells(nxt, te, pos, cnt, cell, cmem, ccnt, geo, band_x0, fs, ev_t, ev_j,
                           cr_t, cr_kind, queue, qoff)
        for b in (i, j):
            predict_collisions(b, te, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem,
                               ccnt, geo, band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, SCAN_ALL,
                               cand, work)
            if PREFETCH and b == i:
                # the partner's stencil rows (prefetched when this event started) are
                # in: now the records of their members, which j's prediction reads
                prefetch_stencil(cell[j], te, pos, cmem, ccnt, geo, band_x0, fs, True)
            queue_update(queue, qoff, ev_t, cr_t, b)
        if collapsed:
            # the state at the collapse: every body synchronised to its time, which
            # becomes the new zero (as at t_stop below)
            rebase(te, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, geo,
                   band_x0, fs, ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff,
                   lastc, cand, work)
            fs[F_T] = 0.0
            return 2
    rebase(t_stop, sp, bp, pos, vel, ang, angv, tloc, cnt, cell, cmem, ccnt, geo, band_x0,
           fs, ev_t, ev_j, ev_cnt, ev_ky, cr_t, cr_kind, queue, qoff, lastc, cand, work)
    fs[F_T] = 0.0
    return 0
