"""Replay real candidate sets of sheared dumbbells: the sorted-order loop of single
``fused_time_to_contact`` calls (as ``predict_collisions`` searches them) against one
``fused_earliest_contact`` call per body.

    python -m granflow.bench.engine.earliest_contact_replay [--pairs 5] [--reps 20]

Set-up: 2000 dumbbells (aspect 1), area fraction 0.5, e = 0.8, Lees-Edwards shear rate
1, advanced by 2.0 time units. For every body, its candidate rows are built the way
``predict_collisions`` builds them on a full re-prediction: the partners seen through
the minimum image whose centres are within 2 x range (range = 2 x bounding radius; the
engine's stencil of cells of side >= range covers about as many) and whose bounding
circles come within range at a finite time t_in (t_in < 0 for those within range now:
r^2 - range^2, minus range^2 more if approaching), in the engine's row layout
[t_in, rx, ry, vx, vy, th_j, w_j, j, ky].

Timed in one numba function per variant (CPU time, the variants interleaved A/B in
pairs, min over the pairs), with the horizon t_max
* ``inf``: a full re-prediction (after a collision, a stale candidate or a re-base);
* ``own``: the body's own earliest contact (found beforehand by brute force), i.e. the
  horizon is already the answer (as when a crossing rescans with a good candidate);
* ``0.25`` and ``0.05``: a fixed horizon of that many time units (0.25 is the mean
  horizon of the engine's searches under shear: they end at the next re-base, every
  half time unit).
(a) the sorted loop: take the row of smallest t_in, stop once t_in > best, else one
single-kernel call up to best, swap-remove the row (``predict_collisions``);
(b) ``fused_earliest_contact`` over all rows at once;
(c) a candidate not in the engine (``candidate_earliest_contact``, below): the best-first
search of (b) with another step bound, from the straight-line motion of each disk
centre, and a cheaper set-up. Its contacts are checked against (b)'s: the same partner,
the same time to 1e-9 (both land within the contact tolerance of the same root); its
``own`` horizon is its own earliest contact.
All copy the rows into a scratch buffer first (the engine writes them while scanning
cells); that copy is timed alone and subtracted. Search steps: evaluations of all disk
pairs at one time, counted by the batched searches in their work arrays (for (a), one
call per single-kernel call, which steps exactly as the single kernel does).
"""

import argparse
import math
import time
from decimal import Decimal, localcontext

import numba as nb
import numpy as np

import granflow as gf
from granflow.shapes.disk_pair import APPROACH_TOL, F_TOL, SERIES_MAX, safe_step
from granflow.shapes.fused_disks import (BATCH_WORK_COLS, HEADER, LEFT, PAUSED, TOUCHES,
                                         W_STEPS, _extents, _translating_min,
                                         fused_earliest_contact, fused_time_to_contact)

N_CAND = 64  # rows of the engine's candidate buffer
COLS = 9


def sheared_dumbbells(n=2000, seed=1, duration=2.0):
    scene = gf.Scene(gf.FusedDisks.dumbbell(1.0), gf.NormalRestitution(0.8),
                     gf.LeesEdwards(1.0))
    state = gf.initial_state(scene, n, 0.5, seed=seed)
    sim = gf.Simulation(scene, state)
    sim.advance(duration, record=False)
    return scene, sim.state


def candidate_sets(scene, state):
    """(cand (n, N_CAND, COLS), n_cand (n,)) for a full re-prediction of every body."""
    rng = 2.0 * scene.shape.bounding_radius
    rate = scene.boundary.shear_rate
    lx, ly = state.box
    pos, vel = state.positions, state.velocities
    ang, angv = state.angles, state.angular_velocities
    n = state.n
    cand = np.zeros((n, N_CAND, COLS))
    n_cand = np.zeros(n, dtype=np.int64)
    for i in range(n):
        dy = pos[i, 1] - pos[:, 1]
        ky = np.rint(dy / ly)
        ry = dy - ky * ly
        rx = pos[i, 0] - pos[:, 0] - ky * state.shear_offset
        rx -= lx * np.rint(rx / lx)
        vx = vel[i, 0] - vel[:, 0] - ky * rate * ly
        vy = vel[i, 1] - vel[:, 1]
        r2 = rx * rx + ry * ry
        rv = rx * vx + ry * vy
        near = (r2 < (2.0 * rng) ** 2) & (np.arange(n) != i)
        with np.errstate(invalid="ignore", divide="ignore"):
            disc = rv * rv - (vx * vx + vy * vy) * (r2 - rng * rng)
            t_in = np.where((rv < 0.0) & (disc >= 0.0),
                            (r2 - rng * rng) / (-rv + np.sqrt(np.maximum(disc, 0.0))),
                            np.inf)
        inside = r2 <= rng * rng
        t_in = np.where(inside, r2 - rng * rng - np.where(rv < 0.0, rng * rng, 0.0), t_in)
        js = np.flatnonzero(near & np.isfinite(t_in))[:N_CAND]
        k = len(js)
        n_cand[i] = k
        cand[i, :k] = np.column_stack([t_in[js], rx[js], ry[js], vx[js], vy[js], ang[js],
                                       angv[js], js, ky[js]])
    return cand, n_cand


@nb.njit
def own_earliest(pa, ang, angv, cand, n_cand):
    """Each body's earliest contact over all its rows, by single-kernel calls to inf."""
    out = np.full(len(n_cand), np.inf)
    for i in range(len(n_cand)):
        for r in range(n_cand[i]):
            row = cand[i, r]
            out[i] = min(out[i], fused_time_to_contact(
                pa, pa, row[1], row[2], row[3], row[4], ang[i], angv[i], row[5], row[6],
                np.inf))
    return out


# --- (c) the candidate search: not in the engine (docs/performance.md, "Tried and not
# kept"). The best-first loop of fused_earliest_contact with
# * the straight-line bound: over s >= 0 from t, each disk centre R(th + w (t + s)) o
#   stays within w^2 |o| s^2 / 2 of its tangent line, so d(t + s) = d + d' s + e with
#   |e| <= A s^2 / 2, A = wa^2 max|a| + wb^2 max|b|, and no pair touches while
#   |d + d' s| > sigma + A s^2 / 2, i.e. while
#   f + f' s + (|d'|^2 - sigma A) s^2 - A^2 s^4 / 4 > 0 (f = |d|^2 - sigma^2); for
#   s <= h = sqrt(sigma_min / A) that is at least f + f' s + Q s^2,
#   Q = |d'|^2 - A (sigma + sigma_min / 4): the step is min(h, its smallest positive
#   root). Pairs within the contact tolerance are handled as in the engine (F2 steps).
# * cheaper latency on the set-up path of each row: cos and sin from a table of
#   k pi / 32 and short series (inline; numba's math.cos and math.sin are two libm calls,
#   about 70 ns of latency together here), rotations by an Estrin series, no rotation at
#   t = 0, the window with one division, the step cap's square root only when it caps,
#   and the rows within range now set up and evaluated once in row order before the
#   best-first selection begins (their order in it, ties, is row order too).
# Its times are not the engine's bit for bit (other steps land elsewhere in the band of
# the same root).


def _cis_tables():
    with localcontext() as ctx:
        ctx.prec = 50
        pi = Decimal("3.14159265358979323846264338327950288419716939937510582097494")
        tables = []
        for k in range(64):
            x = pi * k / 32
            c = s = Decimal(0)
            term = Decimal(1)
            for n in range(1, 80):
                c, s = (c + term, s) if n % 4 == 1 else (c, s + term) if n % 4 == 2 else \
                    (c - term, s) if n % 4 == 3 else (c, s - term)
                term = term * x / n
            tables.append((float(c), float(s)))
        step = pi / 32
        p1 = float(step)
        p1 = math.ldexp(math.floor(math.ldexp(math.frexp(p1)[0], 32)), math.frexp(p1)[1] - 32)
        p2 = float(step - Decimal(p1))
        p2 = math.ldexp(math.floor(math.ldexp(math.frexp(p2)[0], 32)), math.frexp(p2)[1] - 32)
        p3 = float(step - Decimal(p1) - Decimal(p2))
    return (np.array([c for c, _ in tables]), np.array([s for _, s in tables]), p1, p2, p3)


_CIS_COS, _CIS_SIN, _PI32_1, _PI32_2, _PI32_3 = _cis_tables()
_CIS_MAX = 1e5  # |k| < 2^20: k times the 32-bit parts of pi / 32 is exact


@nb.njit(inline="always")
def cis(x):
    """cos x, sin x within about 1 ulp: x = k pi / 32 + r (Cody-Waite), |r| <= pi / 64,
    the table at k and series to r^10 (libm beyond |x| = 1e5)."""
    if abs(x) > _CIS_MAX:
        return math.cos(x), math.sin(x)
    k = math.floor(x * (32.0 / math.pi) + 0.5)
    r = ((x - k * _PI32_1) - k * _PI32_2) - k * _PI32_3
    j = int(k) & 63
    r2 = r * r
    sr = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (
        1.0 / 362880.0)))))
    cr = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (
        1.0 / 40320.0 - r2 * (1.0 / 3628800.0)))))
    return _CIS_COS[j] * cr - _CIS_SIN[j] * sr, _CIS_SIN[j] * cr + _CIS_COS[j] * sr


@nb.njit(inline="always")
def turned_estrin(c0, s0, x):
    """``disk_pair.turned`` with the series in Estrin's form (a shorter chain)."""
    if -SERIES_MAX <= x <= SERIES_MAX:
        x2 = x * x
        x4 = x2 * x2
        x8 = x4 * x4
        sx = x * ((1.0 - x2 * (1.0 / 6.0) + x4 * (1.0 / 120.0 - x2 * (1.0 / 5040.0)))
                  + x8 * (1.0 / 362880.0 - x2 * (1.0 / 39916800.0) + x4 * (
                      1.0 / 6227020800.0 - x2 * (1.0 / 1307674368000.0))))
        cx = (1.0 - 0.5 * x2 + x4 * (1.0 / 24.0 - x2 * (1.0 / 720.0))) + x8 * (
            (1.0 / 40320.0 - x2 * (1.0 / 3628800.0) + x4 * (
                1.0 / 479001600.0 - x2 * (1.0 / 87178291200.0)))
            + x8 * (1.0 / 20922789888000.0))
    else:
        cx = math.cos(x)
        sx = math.sin(x)
    return c0 * cx - s0 * sx, s0 * cx + c0 * sx


@nb.njit(inline="always")
def _window_c(rx, ry, vx, vy, reach, t_max):
    """``fused_disks._window`` with one division."""
    lo = 0.0
    hi = t_max
    r2 = rx * rx + ry * ry
    v2 = vx * vx + vy * vy
    if v2 > 0.0:
        rv = rx * vx + ry * vy
        disc = rv * rv - v2 * (r2 - reach * reach)
        if disc < 0.0:
            return math.inf, -math.inf
        sq = math.sqrt(disc)
        inv = 1.0 / v2
        t_out = (sq - rv) * inv
        if t_out < 0.0:
            return math.inf, -math.inf
        lo = max(lo, (-rv - sq) * inv)
        hi = min(hi, t_out)
    elif r2 > reach * reach:
        return math.inf, -math.inf
    return lo, hi


@nb.njit(inline="always")
def _advance_c(pa, pb, rx, ry, vx, vy, ca0, sa0, wa, cb0, sb0, wb, t, hi, la, lb, reach,
               amax, sig_min, floor, limit):
    """``fused_disks._advance`` with the straight-line bound."""
    n = 0
    while t <= hi:
        if max(t, floor) > limit:
            return t, PAUSED, n
        n += 1
        if t == 0.0:
            ca, sa, cb, sb = ca0, sa0, cb0, sb0
        else:
            ca, sa = turned_estrin(ca0, sa0, wa * t)
            cb, sb = turned_estrin(cb0, sb0, wb * t)
        step = math.inf
        for p in range(int(pa[0])):
            pax = ca * pa[HEADER + 3 * p] - sa * pa[HEADER + 3 * p + 1]
            pay = sa * pa[HEADER + 3 * p] + ca * pa[HEADER + 3 * p + 1]
            for q in range(int(pb[0])):
                pbx = cb * pb[HEADER + 3 * q] - sb * pb[HEADER + 3 * q + 1]
                pby = sb * pb[HEADER + 3 * q] + cb * pb[HEADER + 3 * q + 1]
                sigma = 0.5 * (pa[HEADER + 3 * p + 2] + pb[HEADER + 3 * q + 2])
                dx = rx + vx * t + pax - pbx
                dy = ry + vy * t + pay - pby
                gx = vx - wa * pay + wb * pby
                gy = vy + wa * pax - wb * pbx
                f = dx * dx + dy * dy - sigma * sigma
                fp = 2.0 * (dx * gx + dy * gy)
                f_tol = F_TOL * sigma * sigma
                if f <= f_tol:
                    vmax = math.sqrt(vx * vx + vy * vy) + abs(wa) * la + abs(wb) * lb
                    approach = APPROACH_TOL * 2.0 * sigma * vmax
                    if fp < -approach:
                        return t, TOUCHES, n
                    f2 = 2.0 * (reach + la + lb) * amax
                    min_step = math.sqrt(2.0 * F_TOL * sig_min * sig_min
                                         / (2.0 * vmax * vmax + f2))
                    if f + f_tol > 0.0:
                        s = safe_step(f + f_tol, fp, f2)
                    else:
                        s = (fp + approach) / f2
                    step = min(step, max(s, min_step))
                else:
                    q2 = gx * gx + gy * gy - amax * (sigma + 0.25 * sig_min)
                    disc = fp * fp - 4.0 * q2 * f
                    # both roots' forms computed, then selected: a branch on the sign of
                    # f' mispredicts, and one division of selected operands waits for
                    # the selection (both slower)
                    root = math.sqrt(max(disc, 0.0))
                    afp = abs(fp)
                    # (the floors of the denominators only shorten a step: numba raises
                    # on a division by zero, here where f' = 0 or Q = 0)
                    near = 2.0 * f / max(root + afp, 1e-300)
                    far = (root + afp) / max(-2.0 * q2, 1e-300)
                    far = far if far > 0.0 else math.inf
                    s = near if fp < 0.0 else far
                    step = min(step, s if disc >= 0.0 else math.inf)
        if amax * step * step > sig_min:
            step = math.sqrt(sig_min / amax)
        t += step
    return t, LEFT, n


C_KEY, C_T, C_HI, C_A, C_CB, C_SB, C_STATE, C_STEPS = range(8)
_NEW, _SEARCHING, _RESOLVED, _OUT = 0.0, 1.0, 2.0, 3.0


@nb.njit
def candidate_earliest_contact(pa, pb, tha, wa, cand, n_cand, t_max, work):
    """(c): ``fused_earliest_contact``'s contract and best-first loop with the
    straight-line bound (work[r, C_STEPS]: the steps of row r)."""
    la, lb, sig_max, sig_min = _extents(pa, pb)
    reach = sig_max + la + lb
    ca0, sa0 = cis(tha)
    for r in range(n_cand):
        key = max(cand[r, 0], 0.0)
        work[r, C_KEY] = key if key <= t_max else math.inf
        work[r, C_STATE] = _NEW
        work[r, C_STEPS] = 0.0
    first = 0
    while True:
        while first < n_cand and work[first, C_KEY] != 0.0:
            first += 1
        if first < n_cand:  # rows within range now: each set up and evaluated once
            k = first
            first += 1
            k_next = 0.0
        else:
            k = -1
            k_min = math.inf
            k_next = math.inf
            for r in range(n_cand):
                key = work[r, C_KEY]
                k_next = min(k_next, max(k_min, key))
                k = r if key < k_min else k
                k_min = min(k_min, key)
            if k < 0:
                return -1, math.inf
        state = work[k, C_STATE]
        if state == _RESOLVED:
            return k, work[k, C_T]
        rx = cand[k, 1]
        ry = cand[k, 2]
        vx = cand[k, 3]
        vy = cand[k, 4]
        wb = cand[k, 6]
        if state == _NEW:
            spin = abs(wa) * la + abs(wb) * lb
            amax = wa * wa * la + wb * wb * lb
            cb0, sb0 = cis(cand[k, 5])
            if spin == 0.0 or amax == 0.0:
                t = _translating_min(pa, pb, rx, ry, vx, vy, ca0, sa0, cb0, sb0, t_max)
                work[k, C_T] = t
                work[k, C_KEY] = t
                work[k, C_STATE] = _RESOLVED
                continue
            lo, hi = _window_c(rx, ry, vx, vy, reach, t_max)
            if lo > hi:
                work[k, C_KEY] = math.inf
                work[k, C_STATE] = _OUT
                continue
            work[k, C_HI] = hi
            work[k, C_A] = amax
            work[k, C_CB] = cb0
            work[k, C_SB] = sb0
            work[k, C_STATE] = _SEARCHING
            t = lo
        else:
            t = work[k, C_T]
            hi = work[k, C_HI]
            amax = work[k, C_A]
            cb0 = work[k, C_CB]
            sb0 = work[k, C_SB]
        floor = max(cand[k, 0], 0.0)
        t, status, n_steps = _advance_c(pa, pb, rx, ry, vx, vy, ca0, sa0, wa, cb0, sb0, wb,
                                        t, hi, la, lb, reach, amax, sig_min, floor, k_next)
        work[k, C_STEPS] += n_steps
        work[k, C_T] = t
        if status == TOUCHES:
            if max(t, floor) <= k_next:
                return k, t
            work[k, C_KEY] = max(t, floor)  # (after the first pass: k_next was 0)
            work[k, C_STATE] = _RESOLVED
        elif status == LEFT:
            work[k, C_KEY] = math.inf
            work[k, C_STATE] = _OUT
        else:
            work[k, C_KEY] = max(t, floor)


COPY, SORTED, BATCHED, CANDIDATE = 0, 1, 2, 3


@nb.njit(inline="always")
def sorted_search(pa, tha, wa, buf, n, best, work, count):
    """(a), as predict_collisions searches its rows: take the row of smallest t_in, stop
    once t_in > best, else one single-kernel call up to best and swap-remove the row.
    Returns (best, partner, steps, calls); with ``count`` each call is replayed as a
    batch of one row (the same steps) to count them (steps 0 otherwise)."""
    partner = -1.0
    steps = 0.0
    calls = 0.0
    while n > 0:
        k = 0
        for q in range(1, n):
            if buf[q, 0] < buf[k, 0]:
                k = q
        if buf[k, 0] > best:
            break
        if count:
            dt = fused_earliest_contact(pa, pa, tha, wa, buf[k:k + 1], 1, best, work)[1]
            steps += work[0, W_STEPS]
        else:
            dt = fused_time_to_contact(pa, pa, buf[k, 1], buf[k, 2], buf[k, 3], buf[k, 4],
                                       tha, wa, buf[k, 5], buf[k, 6], best)
        calls += 1.0
        if dt < best:
            best = dt
            partner = buf[k, 7]
        n -= 1
        buf[k, :] = buf[n, :]
    return best if partner >= 0.0 else math.inf, partner, steps, calls


def replay(method, count=False):
    """A numba function running ``method`` (COPY: only copy the rows, SORTED: (a),
    BATCHED: (b), CANDIDATE: (c)) over every body ``reps`` times; out[i] = (t, partner,
    steps, calls)."""

    @nb.njit
    def run(pa, ang, angv, cand, n_cand, t_max, buf, work, reps, out):
        for _ in range(reps):
            for i in range(len(n_cand)):
                n = n_cand[i]
                for r in range(n):
                    buf[r, :] = cand[i, r, :]
                if method == SORTED:
                    out[i] = sorted_search(pa, ang[i], angv[i], buf, n, t_max[i], work,
                                           count)
                elif method == BATCHED:
                    k, t = fused_earliest_contact(pa, pa, ang[i], angv[i], buf, n, t_max[i],
                                                  work)
                    out[i, 0] = t
                    out[i, 1] = buf[k, 7] if k >= 0 else -1.0
                    if count:
                        out[i, 2] = work[:n, W_STEPS].sum()
                elif method == CANDIDATE:
                    k, t = candidate_earliest_contact(pa, pa, ang[i], angv[i], buf, n,
                                                      t_max[i], work)
                    out[i, 0] = t
                    out[i, 1] = buf[k, 7] if k >= 0 else -1.0
                    if count:
                        out[i, 2] = work[:n, C_STEPS].sum()
                else:
                    out[i, 0] = buf[0, 1]

    return run


def cpu(fn, *args):
    t0 = time.process_time()
    fn(*args)
    return time.process_time() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=5, help="A/B pairs per horizon")
    ap.add_argument("--reps", type=int, default=20, help="passes over all bodies per timing")
    args = ap.parse_args()
    scene, state = sheared_dumbbells()
    pa = scene.shape.params()
    cand, n_cand = candidate_sets(scene, state)
    ang, angv = state.angles, state.angular_velocities
    n = state.n
    own = own_earliest(pa, ang, angv, cand, n_cand)
    print(f"{n} bodies, {n_cand.mean():.2f} candidate rows per body (max {n_cand.max()}), "
          f"{np.isfinite(own).mean():.3f} of them with a contact")
    buf = np.zeros((N_CAND, COLS))
    work = np.zeros((N_CAND, max(BATCH_WORK_COLS, C_STEPS + 1)))
    runs = {m: replay(m) for m in (COPY, SORTED, BATCHED, CANDIDATE)}
    counts = {m: replay(m, count=True) for m in (SORTED, BATCHED, CANDIDATE)}
    own_c = np.zeros((n, 4))
    counts[CANDIDATE](pa, ang, angv, cand, n_cand, np.full(n, np.inf), buf, work, 1, own_c)
    for label, t_max in (("inf", np.full(n, np.inf)), ("own", own),
                         ("0.25", np.full(n, 0.25)), ("0.05", np.full(n, 0.05))):
        horizon = {m: t_max for m in runs}
        if label == "own":
            horizon[CANDIDATE] = own_c[:, 0]
        res = {}
        for m in (SORTED, BATCHED, CANDIDATE):
            res[m] = np.zeros((n, 4))
            counts[m](pa, ang, angv, cand, n_cand, horizon[m], buf, work, 1, res[m])
        # the same earliest time, bit for bit (the sorted loop, like predict_collisions,
        # keeps only a contact earlier than its horizon), and at t_max = inf the
        # smallest single-kernel time over all rows
        t_b = np.where(res[BATCHED][:, 0] < t_max, res[BATCHED][:, 0], np.inf)
        assert np.array_equal(res[SORTED][:, 0], t_b), "batched and sorted disagree"
        if label == "inf":
            assert np.array_equal(res[BATCHED][:, 0], own)
        # (c) finds the same contacts as (b), to within the contact tolerance
        if label != "own":
            b_t, c_t = res[BATCHED][:, 0], res[CANDIDATE][:, 0]
            assert np.array_equal(np.isfinite(b_t), np.isfinite(c_t)), "(c) and (b) disagree"
            hit = np.isfinite(b_t)
            assert np.array_equal(res[BATCHED][hit, 1], res[CANDIDATE][hit, 1])
            assert np.all(np.abs(b_t[hit] - c_t[hit]) <= 1e-9), "(c) and (b) disagree"
        times = {m: [] for m in runs}
        out = np.zeros((n, 4))
        for m, run in runs.items():  # compile
            run(pa, ang, angv, cand, n_cand, horizon[m], buf, work, 1, out)
        for _ in range(args.pairs):
            for m, run in runs.items():
                times[m].append(cpu(run, pa, ang, angv, cand, n_cand, horizon[m], buf,
                                    work, args.reps, out))
        per = 1e9 / (n * args.reps)
        copy = min(times[COPY]) * per
        a, b, c = (min(times[m]) * per - copy for m in (SORTED, BATCHED, CANDIDATE))
        print(f"t_max {label:>4}: (a) sorted loop {a:5.0f} ns, "
              f"{res[SORTED][:, 2].mean():5.2f} steps, {res[SORTED][:, 3].mean():.2f} "
              f"calls | (b) batched {b:5.0f} ns, {res[BATCHED][:, 2].mean():5.2f} steps | "
              f"b/a {b / a:.3f} | (c) candidate {c:5.0f} ns, "
              f"{res[CANDIDATE][:, 2].mean():5.2f} steps, b/c {b / c:.3f} (min of "
              f"{args.pairs} interleaved rounds, copy {copy:.0f} ns subtracted)")
        print("             (a) " + " ".join(f"{x * per - copy:.0f}" for x in times[SORTED])
              + " | (b) " + " ".join(f"{x * per - copy:.0f}" for x in times[BATCHED])
              + " | (c) " + " ".join(f"{x * per - copy:.0f}" for x in times[CANDIDATE]))


if __name__ == "__main__":
    main()
