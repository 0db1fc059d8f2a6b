"""The retrospective (time-stepped) loop, written once and specialised per component types.

This file is a template, specialised by ``granflow.codegen`` exactly like
``event_loop.py``: the block between the ``SPECIALISATION`` markers is replaced by
imports of one scene's kernels (the same aliases: shape_time_to_contact, shape_contact,
shape_gap, rule_impulse, boundary_image) and compile-time flags (SHEARED, ROTATING,
DISSIPATIVE, RECORD, DIAGNOSE). Left as it is, it is the disk / periodic / elastic /
logging / diagnosing variant.

Method (Rebertus & Sando 1977; Allen, Frenkel & Talbot 1989; the paper's section 2).
One attempt at a step of length h from the step start (arrays ``*0``):

1. free flight of every body by h (positions wrapped into the box with the boundary's
   images: leaving through the top shifts x by the shear offset and v_x by
   shear_rate * ly, as ``event_loop.cross`` does);
2. the pairs overlapping now (cell list, shape ``gap``) are rewound to the step start
   (the relative motion through an image is a straight line) and their contact time
   inside the step is solved with the shape's ``time_to_contact`` over [0, h];
3. sorted by contact time, each pair whose bodies have not collided yet in this step is
   rewound to contact, collided with the rule's impulse (arms and normal from the
   shape's ``contact``, impulse on i, torque ca x P: as ``event_loop.collide``) and
   advanced to the step end; a pair with a body that already collided is a dropped
   secondary collision;
4. if an overlap (gap below -tol) remains, the attempt is abandoned: with ``adaptive``
   the step restarts from its start with h halved (down to dt / 2^max_halvings, where
   the step is accepted as it is), and after ``grow_after`` accepted steps in a row
   without an overlap the step doubles back up to the user's dt; without ``adaptive``
   the step is accepted and the overlap counted. An inherited overlap - a pair that
   already overlapped at the step start (left so by an accepted step, or a resting
   contact at the tolerance) and ends it no deeper (within tol) - is counted but does
   not halve the step, since no shorter step removes it; halving for it used to shrink
   every following step to the smallest one until the pair separated, a stall.
5. with DIAGNOSE, an accepted step is audited: every pair whose trajectories (free
   flights between at most one collision per body) came within range is searched for a
   contact inside the step with ``time_to_contact``; one found in a pair not
   overlapping at the end is a missed collision (it passed through or grazed).

Times inside ``run`` are relative to the start of the call; the shear offset is kept in
[0, lx) and re-based every step. Return status of ``run``: 0 reached t_stop, 1 the
collision log has no room for another step.
"""

import math

import numba as nb
import numpy as np

from granflow.integrators.collision import execute_collision, log_collision
from granflow.integrators.periodic_index import nearest_image, neighbour_band

# --- SPECIALISATION BEGIN ---
from granflow.shapes.disk import disk_time_to_contact as shape_time_to_contact
from granflow.shapes.disk import disk_contact as shape_contact
from granflow.shapes.disk import disk_gap as shape_gap
from granflow.rules.normal_restitution import normal_restitution_impulse as rule_impulse
from granflow.boundaries.periodic import periodic_image as boundary_image

SHEARED = False
ROTATING = False
DISSIPATIVE = False
RECORD = True
DIAGNOSE = True
# --- SPECIALISATION END ---

INF = math.inf

# geo = [lx, ly, range, shear_rate, overlap tolerance (length)]
G_LX = 0
G_LY = 1
G_RANGE = 2
G_GAMMA = 3
G_TOL = 4

# indices into the float scalars array ``fs``
F_T = 0          # time reached in the current call
F_OFFSET = 1     # shear offset at the current time, in [0, lx)
F_DT = 2         # current step (adaptive)
F_DT_USER = 3    # the user's step
F_DT_MIN = 4     # smallest step (dt / 2^max_halvings)
F_ELOST = 5      # energy lost in collisions (cumulative)
F_MAXOV = 6      # deepest overlap left at the end of an accepted step (length)
F_SKIN_CUT = 7   # audit steps whose skin had to be clipped to the box (count, float)

# indices into the integer counters array ``ic``
I_COLL = 0        # collisions with an impulse
I_STEPS = 1       # accepted steps
I_ATTEMPTS = 2    # attempted steps (accepted + abandoned)
I_HALVINGS = 3    # steps abandoned and halved
I_DROPPED = 4     # secondary collisions dropped in accepted steps
I_MISSED = 5      # collisions missed inside accepted steps (DIAGNOSE)
I_OVSTEPS = 6     # accepted steps that left an overlap
I_OVPAIRS = 7     # overlapping pairs left at the end of accepted steps (sum)
I_NOROOT = 8      # overlapping pairs with no contact found inside their step (accepted)
I_GRAZE = 9       # executed contacts found not approaching (no impulse)
I_LOG = 10        # entries in the collision log
I_LIMIT = 11      # steps accepted at the smallest step with an overlap left
I_ADAPTIVE = 12   # 1 if adaptive
I_STREAK = 13     # accepted steps in a row without an overlap at the current step
I_GROW_AFTER = 14  # the step doubles after this many accepted steps in a row
NCOUNT = 15


@nb.njit(cache=True)
def wrap_body(i, pos, vel, geo, bp, offset):
    """Bring body i into [0, lx) x [0, ly) through the boundary's images at the current
    shear offset: the image row ky = floor(y / ly) sits at (x + ky offset, y + ky ly)
    and moves with v_x + ky shear_rate ly, so the body becomes the image -ky of itself."""
    lx = geo[G_LX]
    ly = geo[G_LY]
    y = pos[i, 1]
    if y >= ly or y < 0.0:
        ky = math.floor(y / ly)
        sx, sy, svx = boundary_image(bp, lx, ly, offset, ky)
        pos[i, 0] -= sx
        y -= sy
        vel[i, 0] -= svx
        if y >= ly:
            y -= ly
            sx, sy, svx = boundary_image(bp, lx, ly, offset, 1)
            pos[i, 0] -= sx
            vel[i, 0] -= svx
        if y < 0.0:
            y = 0.0
        pos[i, 1] = y
    x = pos[i, 0]
    if x >= lx or x < 0.0:
        x -= lx * math.floor(x / lx)
        if x >= lx:
            x -= lx
        if x < 0.0:
            x = 0.0
        pos[i, 0] = x


@nb.njit(cache=True)
def neighbour_pairs(bp, pos, geo, offset, reach, head, nxt):
    """Every pair (i < j, through its one image within reach) with centre distance
    below ``reach``: arrays (i, j, ky, rx, ry, svx), r = r_i - r_j - image shift.

    Cells of width and height >= reach; positions must lie in the box, and each side
    must be at least 2 reach so that a pair has at most one image within reach.
    """
    lx = geo[G_LX]
    ly = geo[G_LY]
    n = pos.shape[0]
    nx = max(1, int(lx / (reach * (1.0 + 1e-9))))
    ny = max(1, int(ly / (reach * (1.0 + 1e-9))))
    if nx * ny > head.shape[0]:  # never for reach >= range (head is sized for that)
        nx = max(1, head.shape[0] // ny)
    w = lx / nx
    hh = ly / ny
    for c in range(nx * ny):
        head[c] = -1
    band = np.empty(n, np.int64)
    for i in range(n):
        b = int(pos[i, 1] / hh)
        if b >= ny:
            b = ny - 1
        if b < 0:
            b = 0
        a = int(pos[i, 0] / w)
        if a >= nx:
            a = nx - 1
        if a < 0:
            a = 0
        band[i] = b
        c = b * nx + a
        nxt[i] = head[c]
        head[c] = i
    cap = 8 * n + 16
    pi = np.empty(cap, np.int64)
    pj = np.empty(cap, np.int64)
    pk = np.empty(cap, np.int64)
    prx = np.empty(cap)
    pry = np.empty(cap)
    psv = np.empty(cap)
    count = 0
    r2max = reach * reach
    for i in range(n):
        b = band[i]
        xi = pos[i, 0]
        yi = pos[i, 1]
        for db in range(-1, 2):
            bb, ky = neighbour_band(b, db, ny)
            sx, sy, svx = boundary_image(bp, lx, ly, offset, ky)
            xc = xi - sx
            c_lo = int(math.floor((xc - reach) / w))
            c_hi = int(math.floor((xc + reach) / w))
            ncell = c_hi - c_lo + 1
            if ncell > nx:
                ncell = nx
            for cc in range(c_lo, c_lo + ncell):
                ca = cc % nx
                j = head[bb * nx + ca]
                while j >= 0:
                    if j > i:
                        rx = nearest_image(xi - pos[j, 0] - sx, lx)
                        ry = yi - pos[j, 1] - sy
                        if rx * rx + ry * ry < r2max:
                            if count == cap:
                                cap *= 2
                                pi2 = np.empty(cap, np.int64)
                                pj2 = np.empty(cap, np.int64)
                                pk2 = np.empty(cap, np.int64)
                                prx2 = np.empty(cap)
                                pry2 = np.empty(cap)
                                psv2 = np.empty(cap)
                                pi2[:count] = pi[:count]
                                pj2[:count] = pj[:count]
                                pk2[:count] = pk[:count]
                                prx2[:count] = prx[:count]
                                pry2[:count] = pry[:count]
                                psv2[:count] = psv[:count]
                                pi, pj, pk, prx, pry, psv = pi2, pj2, pk2, prx2, pry2, psv2
                            pi[count] = i
                            pj[count] = j
                            pk[count] = ky
                            prx[count] = rx
                            pry[count] = ry
                            psv[count] = svx
                            count += 1
                    j = nxt[j]
    return pi[:count], pj[:count], pk[:count], prx[:count], pry[:count], psv[:count]


@nb.njit(cache=True)
def overlapping(sp, bp, pos, ang, geo, offset, head, nxt, tol):
    """(i, j, gap) arrays of the pairs whose gap is below -tol now (any image)."""
    pi, pj, pk, prx, pry, psv = neighbour_pairs(bp, pos, geo, offset, geo[G_RANGE],
                                                head, nxt)
    keep = np.zeros(len(pi), np.bool_)
    gaps = np.empty(len(pi))
    for p in range(len(pi)):
        gaps[p] = shape_gap(sp, sp, prx[p], pry[p], ang[pi[p]], ang[pj[p]])
        if gaps[p] < -tol:
            keep[p] = True
    return pi[keep], pj[keep], gaps[keep]


@nb.njit(cache=True)
def start_gap(i, j, sp, bp, pos0, ang0, geo, offset0):
    """Gap of bodies i and j at the step start (positions pos0 in the box, shear offset
    offset0), through the image row ky in {-1, 0, 1} that brings them closest."""
    lx = geo[G_LX]
    ly = geo[G_LY]
    best = INF
    bx = 0.0
    by = 0.0
    for ky in range(-1, 2):
        sx, sy, svx = boundary_image(bp, lx, ly, offset0, ky)
        rx = nearest_image(pos0[i, 0] - pos0[j, 0] - sx, lx)
        ry = pos0[i, 1] - pos0[j, 1] - sy
        if rx * rx + ry * ry < best:
            best = rx * rx + ry * ry
            bx = rx
            by = ry
    return shape_gap(sp, sp, bx, by, ang0[i], ang0[j])


@nb.njit(cache=True, inline="always")
def body_at(i, t, h, pos, vel, ang, angv, tcol, dv, dw):
    """Position, velocity, angle and spin of body i at time t of the step [0, h], from
    its state at the step end (in the end frame) and its one collision (at tcol, with
    velocity jump dv and spin jump dw)."""
    x = pos[i, 0] - vel[i, 0] * (h - t)
    y = pos[i, 1] - vel[i, 1] * (h - t)
    th = ang[i] - angv[i] * (h - t)
    vx = vel[i, 0]
    vy = vel[i, 1]
    w = angv[i]
    tc = tcol[i]
    if tc <= h and t < tc:
        xc = pos[i, 0] - vel[i, 0] * (h - tc)
        yc = pos[i, 1] - vel[i, 1] * (h - tc)
        thc = ang[i] - angv[i] * (h - tc)
        vx -= dv[i, 0]
        vy -= dv[i, 1]
        w -= dw[i]
        x = xc - vx * (tc - t)
        y = yc - vy * (tc - t)
        th = thc - w * (tc - t)
    return x, y, th, vx, vy, w


@nb.njit(cache=True)
def peculiar_speed(pos, vel, geo):
    """Largest |v - u(y)| over the bodies (u the mean shear flow)."""
    vmax = 0.0
    g = geo[G_GAMMA]
    half = 0.5 * geo[G_LY]
    for i in range(pos.shape[0]):
        vx = vel[i, 0]
        if SHEARED:
            vx -= g * (pos[i, 1] - half)
        s = math.sqrt(vx * vx + vel[i, 1] * vel[i, 1])
        if s > vmax:
            vmax = s
    return vmax


@nb.njit(cache=True)
def audit(h, sp, bp, pos, vel, ang, angv, pos0, vel0, geo, fs, offset, head, nxt, tcol,
          partner, dv, dw):
    """Collisions missed inside the accepted step [0, h] (see the module docstring)."""
    rng = geo[G_RANGE]
    g = abs(geo[G_GAMMA]) if SHEARED else 0.0
    vp = max(peculiar_speed(pos, vel, geo), peculiar_speed(pos0, vel0, geo))
    # relative displacement in the step of two bodies within reach = rng + skin
    denom = 1.0 - g * h
    skin_max = 0.5 * min(geo[G_LX], geo[G_LY]) - rng
    if denom > 0.0:
        skin = (2.0 * vp + g * rng) * h / denom * (1.0 + 1e-9) + 1e-12 * rng
    else:
        skin = INF
    if skin > skin_max:
        skin = skin_max
        fs[F_SKIN_CUT] += 1.0
    pi, pj, pk, prx, pry, psv = neighbour_pairs(bp, pos, geo, offset, rng + skin, head,
                                                nxt)
    tol = geo[G_TOL]
    missed = 0
    for p in range(len(pi)):
        i = pi[p]
        j = pj[p]
        if shape_gap(sp, sp, prx[p], pry[p], ang[i], ang[j]) < -tol:
            continue  # an overlap, counted as such
        ti = tcol[i] if tcol[i] <= h else h
        tj = tcol[j] if tcol[j] <= h else h
        k1 = min(ti, tj)
        k2 = max(ti, tj)
        together = partner[i] == j and partner[j] == i
        found = False
        for s in range(3):
            a = 0.0 if s == 0 else (k1 if s == 1 else k2)
            b = k1 if s == 0 else (k2 if s == 1 else h)
            if b <= a:
                continue
            if together and b <= k1:
                continue  # the executed collision ends this segment
            xi, yi, thi, vxi, vyi, wi = body_at(i, a, h, pos, vel, ang, angv, tcol, dv, dw)
            xj, yj, thj, vxj, vyj, wj = body_at(j, a, h, pos, vel, ang, angv, tcol, dv, dw)
            # the pair's separation at a: its end value moved back along each body's path
            rx = prx[p] - (pos[i, 0] - xi) + (pos[j, 0] - xj) + psv[p] * (h - a)
            ry = pry[p] - (pos[i, 1] - yi) + (pos[j, 1] - yj)
            vx = vxi - vxj - psv[p]
            vy = vyi - vyj
            # bounding circles: skip segments in which the centres stay beyond range
            dd = b - a
            r2 = rx * rx + ry * ry
            if r2 > rng * rng:
                rv = rx * vx + ry * vy
                v2 = vx * vx + vy * vy
                if rv >= 0.0 or v2 == 0.0:
                    continue
                tmin = min(-rv / v2, dd)
                mx = rx + vx * tmin
                my = ry + vy * tmin
                if mx * mx + my * my > rng * rng:
                    continue
            if not ROTATING:
                wi = 0.0
                wj = 0.0
            tc = shape_time_to_contact(sp, sp, rx, ry, vx, vy, thi, wi, thj, wj, dd)
            if tc < dd:
                found = True
                break
        if found:
            missed += 1
    return missed


@nb.njit(cache=True)
def attempt(h, t0, sp, rp, bp, pos, vel, ang, angv, pos0, vel0, ang0, angv0, lastc,
            tcol, partner, dv, dw, geo, fs, local, head, nxt, log_t, log_i, log_j, log_p,
            log_r, log_c, log_e, log_k0):
    """One attempt at the step [t0, t0 + h] from the step-start arrays ``*0``.

    Leaves the end state in pos, vel, ang, angv and the attempt's counts in ``local``
    (collisions, dropped, no-root, grazing, log entries, overlapping pairs left that a
    shorter step could remove, all overlapping pairs left);
    returns (deepest overlap left, energy lost).
    """
    n = pos.shape[0]
    lx = geo[G_LX]
    ly = geo[G_LY]
    tol = geo[G_TOL]
    offset = fs[F_OFFSET]
    if SHEARED:
        offset += geo[G_GAMMA] * ly * h
        offset -= lx * math.floor(offset / lx)
    for q in range(len(local)):
        local[q] = 0
    # 1. free flight
    for i in range(n):
        pos[i, 0] = pos0[i, 0] + vel0[i, 0] * h
        pos[i, 1] = pos0[i, 1] + vel0[i, 1] * h
        vel[i, 0] = vel0[i, 0]
        vel[i, 1] = vel0[i, 1]
        ang[i] = ang0[i]
        angv[i] = angv0[i]
        if ROTATING:
            ang[i] = ang0[i] + angv0[i] * h
        wrap_body(i, pos, vel, geo, bp, offset)
        tcol[i] = INF
        partner[i] = -1
        dv[i, 0] = 0.0
        dv[i, 1] = 0.0
        dw[i] = 0.0
    # 2. overlapping pairs and their contact times
    pi, pj, pk, prx, pry, psv = neighbour_pairs(bp, pos, geo, offset, geo[G_RANGE], head,
                                                nxt)
    m = len(pi)
    ct = np.empty(m)
    cidx = np.empty(m, np.int64)
    nc = 0
    for p in range(m):
        i = pi[p]
        j = pj[p]
        if shape_gap(sp, sp, prx[p], pry[p], ang[i], ang[j]) < -tol:
            vx = vel[i, 0] - vel[j, 0] - psv[p]
            vy = vel[i, 1] - vel[j, 1]
            wi = angv[i] if ROTATING else 0.0
            wj = angv[j] if ROTATING else 0.0
            tc = shape_time_to_contact(sp, sp, prx[p] - vx * h, pry[p] - vy * h, vx, vy,
                                       ang0[i], wi, ang0[j], wj, h)
            if tc <= h:
                ct[nc] = tc
                cidx[nc] = p
                nc += 1
            else:
                local[2] += 1
    # 3. first collision of each body, in time order
    order = np.argsort(ct[:nc], kind="mergesort")
    elost_total = 0.0
    for q in range(nc):
        p = cidx[order[q]]
        tc = ct[order[q]]
        i = pi[p]
        j = pj[p]
        if tcol[i] <= h or tcol[j] <= h:
            local[1] += 1
            continue
        svx = psv[p]
        vx = vel[i, 0] - vel[j, 0] - svx
        vy = vel[i, 1] - vel[j, 1]
        rx = prx[p] - vx * (h - tc)
        ry = pry[p] - vy * (h - tc)
        thi = 0.0
        thj = 0.0
        wi = 0.0
        wj = 0.0
        if ROTATING:
            wi = angv[i]
            wj = angv[j]
            thi = ang0[i] + wi * tc
            thj = ang0[j] + wj * tc
        t_abs = t0 + tc
        hit = execute_collision(shape_contact, rule_impulse, ROTATING, DISSIPATIVE, sp, rp,
                                rx, ry, vx, vy, thi, wi, thj, wj, t_abs - lastc[i],
                                t_abs - lastc[j])
        tcol[i] = tc
        tcol[j] = tc
        partner[i] = j
        partner[j] = i
        if not hit.approaching:
            local[3] += 1
            continue
        rest = h - tc
        dv[i, 0] = hit.dvx
        dv[i, 1] = hit.dvy
        dv[j, 0] = -hit.dvx
        dv[j, 1] = -hit.dvy
        for b in (i, j):
            vel[b, 0] += dv[b, 0]
            vel[b, 1] += dv[b, 1]
            pos[b, 0] += dv[b, 0] * rest
            pos[b, 1] += dv[b, 1] * rest
        if ROTATING:
            dw[i] = hit.dwi
            dw[j] = hit.dwj
            angv[i] += dw[i]
            angv[j] += dw[j]
            ang[i] += dw[i] * rest
            ang[j] += dw[j] * rest
        wrap_body(i, pos, vel, geo, bp, offset)
        wrap_body(j, pos, vel, geo, bp, offset)
        if DISSIPATIVE:
            elost_total += hit.energy_lost
        local[0] += 1
        if RECORD:
            log_collision(log_k0 + local[4], t_abs, i, j, hit.px, hit.py, rx, ry, hit.cax,
                          hit.cay, hit.energy_lost, log_t, log_i, log_j, log_p, log_r,
                          log_c, log_e)
            local[4] += 1
    # 4. overlaps left: all of them (local[6]), and those a shorter step can remove
    # (local[5]): the pairs that end the step deeper (by more than tol) than they
    # started it. A pair that already overlapped at the step start (an accepted step
    # left it so, or a resting contact sits at the tolerance) and is no deeper now is
    # inherited: halving cannot remove it.
    deepest = 0.0
    if nc > 0 or local[2] > 0:
        ov_i, ov_j, ov_g = overlapping(sp, bp, pos, ang, geo, offset, head, nxt, tol)
        local[6] = len(ov_i)
        for q in range(len(ov_i)):
            if -ov_g[q] > deepest:
                deepest = -ov_g[q]
            g0 = start_gap(ov_i[q], ov_j[q], sp, bp, pos0, ang0, geo, fs[F_OFFSET])
            if ov_g[q] < g0 - tol:
                local[5] += 1
    return deepest, elost_total


@nb.njit(cache=True)
def run(t_stop, sp, rp, bp, pos, vel, ang, angv, pos0, vel0, ang0, angv0, lastc, tcol,
        partner, dv, dw, geo, fs, ic, head, nxt, log_t, log_i, log_j, log_p, log_r,
        log_c, log_e):
    """Accepted steps until t_stop (times relative to the call's start, re-based at
    its end), or until the log has no room for another step (status 1)."""
    n = pos.shape[0]
    log_cap = len(log_t)
    local = np.zeros(7, np.int64)
    adaptive = ic[I_ADAPTIVE] != 0
    t = 0.0
    while t < t_stop:
        if RECORD and log_cap - ic[I_LOG] < n // 2 + 1:
            fs[F_T] = t
            for i in range(n):
                lastc[i] -= t
            return 1
        dt = fs[F_DT]
        h = dt
        last = False
        if t + h * (1.0 + 1e-9) >= t_stop:  # no sliver of a step left by rounding
            h = t_stop - t
            last = True
        for i in range(n):
            pos0[i, 0] = pos[i, 0]
            pos0[i, 1] = pos[i, 1]
            vel0[i, 0] = vel[i, 0]
            vel0[i, 1] = vel[i, 1]
            ang0[i] = ang[i]
            angv0[i] = angv[i]
        while True:
            ic[I_ATTEMPTS] += 1
            deepest, elost = attempt(h, t, sp, rp, bp, pos, vel, ang, angv, pos0, vel0,
                                     ang0, angv0, lastc, tcol, partner, dv, dw, geo, fs,
                                     local, head, nxt, log_t, log_i, log_j, log_p, log_r,
                                     log_c, log_e, ic[I_LOG])
            if local[5] == 0 or not adaptive or 0.5 * h < fs[F_DT_MIN]:
                break
            ic[I_HALVINGS] += 1
            ic[I_STREAK] = 0
            h *= 0.5
            last = False
            fs[F_DT] = h
        # accept
        offset = fs[F_OFFSET]
        if SHEARED:
            offset += geo[G_GAMMA] * geo[G_LY] * h
            offset -= geo[G_LX] * math.floor(offset / geo[G_LX])
            if offset >= geo[G_LX]:
                offset -= geo[G_LX]
        if DIAGNOSE:
            ic[I_MISSED] += audit(h, sp, bp, pos, vel, ang, angv, pos0, vel0, geo, fs,
                                  offset, head, nxt, tcol, partner, dv, dw)
        fs[F_OFFSET] = offset
        ic[I_STEPS] += 1
        ic[I_COLL] += local[0]
        ic[I_DROPPED] += local[1]
        ic[I_NOROOT] += local[2]
        ic[I_GRAZE] += local[3]
        ic[I_LOG] += local[4]
        if local[6] > 0:
            ic[I_OVSTEPS] += 1
            ic[I_OVPAIRS] += local[6]
        if local[5] > 0 and adaptive:
            ic[I_LIMIT] += 1
        if deepest > fs[F_MAXOV]:
            fs[F_MAXOV] = deepest
        if DISSIPATIVE:
            fs[F_ELOST] += elost
        for i in range(n):
            if tcol[i] <= h:
                lastc[i] = t + tcol[i]
        if last:
            t = t_stop
        else:
            t += h
            if adaptive and local[5] == 0 and fs[F_DT] < fs[F_DT_USER]:
                ic[I_STREAK] += 1
                if ic[I_STREAK] >= ic[I_GROW_AFTER]:
                    ic[I_STREAK] = 0
                    grown = 2.0 * fs[F_DT]
                    fs[F_DT] = grown if grown < fs[F_DT_USER] else fs[F_DT_USER]
    fs[F_T] = t
    for i in range(n):
        lastc[i] -= t
    return 0
