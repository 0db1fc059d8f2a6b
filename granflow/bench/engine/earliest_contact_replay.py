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
(b) ``fused_earliest_contact`` over all rows at once.
Both copy the rows into a scratch buffer first (the engine writes them while scanning
cells); that copy is timed alone and subtracted. Search steps: evaluations of all disk
pairs at one time, counted by ``fused_earliest_contact`` in its work array (for (a), one
call per single-kernel call, which steps exactly as the single kernel does).
"""

import argparse
import math
import time

import numba as nb
import numpy as np

import granflow as gf
from granflow.shapes.fused_disks import (BATCH_WORK_COLS, W_STEPS, fused_earliest_contact,
                                         fused_time_to_contact)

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


COPY, SORTED, BATCHED = 0, 1, 2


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
    BATCHED: (b)) over every body ``reps`` times; out[i] = (t, partner, steps, calls)."""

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
    work = np.zeros((N_CAND, BATCH_WORK_COLS))
    runs = {m: replay(m) for m in (COPY, SORTED, BATCHED)}
    counts = {m: replay(m, count=True) for m in (SORTED, BATCHED)}
    for label, t_max in (("inf", np.full(n, np.inf)), ("own", own),
                         ("0.25", np.full(n, 0.25)), ("0.05", np.full(n, 0.05))):
        res = {}
        for m in (SORTED, BATCHED):
            res[m] = np.zeros((n, 4))
            counts[m](pa, ang, angv, cand, n_cand, t_max, buf, work, 1, res[m])
        # the same earliest time, bit for bit (the sorted loop, like predict_collisions,
        # keeps only a contact earlier than its horizon), and at t_max = inf the
        # smallest single-kernel time over all rows
        t_b = np.where(res[BATCHED][:, 0] < t_max, res[BATCHED][:, 0], np.inf)
        assert np.array_equal(res[SORTED][:, 0], t_b), "batched and sorted disagree"
        if label == "inf":
            assert np.array_equal(res[BATCHED][:, 0], own)
        times = {m: [] for m in runs}
        out = np.zeros((n, 4))
        for run in runs.values():  # compile
            run(pa, ang, angv, cand, n_cand, t_max, buf, work, 1, out)
        for _ in range(args.pairs):
            for m, run in runs.items():
                times[m].append(cpu(run, pa, ang, angv, cand, n_cand, t_max, buf, work,
                                    args.reps, out))
        per = 1e9 / (n * args.reps)
        copy = min(times[COPY]) * per
        a, b = (min(times[m]) * per - copy for m in (SORTED, BATCHED))
        print(f"t_max {label:>4}: (a) sorted loop {a:5.0f} ns, "
              f"{res[SORTED][:, 2].mean():5.2f} steps, {res[SORTED][:, 3].mean():.2f} "
              f"calls | (b) batched {b:5.0f} ns, {res[BATCHED][:, 2].mean():5.2f} steps | "
              f"b/a {b / a:.3f} (min of {args.pairs} A/B pairs, copy {copy:.0f} ns "
              "subtracted)")
        print("             (a) " + " ".join(f"{x * per - copy:.0f}" for x in times[SORTED])
              + " | (b) " + " ".join(f"{x * per - copy:.0f}" for x in times[BATCHED]))


if __name__ == "__main__":
    main()
