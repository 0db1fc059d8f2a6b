"""``fused_earliest_contact`` (the batched shape kernel) against ``fused_time_to_contact``.

Contract: for candidate rows [t_in, rx, ry, vx, vy, thb, wb, ...] of one body a, it
returns the row k touching first and its time t, where t equals bit for bit the single
kernel's time of row k, no row's single-kernel time is smaller, and (-1, inf) when no
row touches by t_max. Column 0 is a lower bound of the row's contact time (or <= 0);
``cand`` is only read. The single kernel itself is tested in test_time_to_contact.py.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import granflow as gf
from granflow.contact import Body, contact_geometry
from granflow.shapes.fused_disks import (BATCH_WORK_COLS, FUSED_KERNELS, W_STEPS,
                                         fused_earliest_contact, fused_time_to_contact)
from granflow.testing import strategies as gst
from granflow.testing.contract import contact_velocity, touching_pair

SPEED = 2.0
SPIN = 8.0
KINDS = ("free", "touch", "graze", "overlap", "recede", "still")
# an asymmetric 3-disk body (centre of mass not its centroid: inertia given)
TRIPLE = gf.FusedDisks(offsets=[[-0.7, 0.1], [0.2, -0.3], [0.45, 0.5]],
                       diameters=[1.0, 0.55, 0.8], moment_of_inertia=0.4)
shapes = st.one_of(gst.dumbbells(min_aspect=0.2, max_aspect=1.5), st.just(TRIPLE),
                   gst.fused_disks(k=st.just(3)))


def _unit(theta):
    return np.array([math.cos(theta), math.sin(theta)])


def _touching(draw, sa, a_t, sb, vb):
    """Body b (velocity vb, random spin) touching a_t (gap 0 by construction)."""
    return touching_pair(sb, sa, a_t, draw(gst.angles()), _unit(draw(gst.angles())),
                         (draw(st.integers(0, 7)), draw(st.integers(0, 7))), vb,
                         draw(gst.spins(SPIN)))


def _partner(draw, sa, a0, sb, kind):
    """Body b at time 0 relative to a0: a random pair of the given kind."""
    reach = sa.bounding_radius + sb.bounding_radius
    # b's velocity: relative speed at least 0.1 (a search to t_max = inf ends when the
    # centres leave reach of each other, after about reach / |v| time units; see also
    # candidate_sets)
    vb = a0.velocity - draw(gst.reals(0.1, SPEED)) * _unit(draw(gst.angles()))
    if kind in ("free", "still"):
        b0 = Body(a0.position - draw(gst.reals(0.0, reach + 3.0)) * _unit(
            draw(gst.angles())), vb, draw(gst.angles()),
            0.0 if kind == "still" else draw(gst.spins(SPIN)))
    elif kind in ("touch", "graze"):
        tau = draw(gst.reals(0.0, 2.0))
        a_t = a0.moved(tau)
        b_t = _touching(draw, sa, a_t, sb, vb)
        if kind == "graze":  # normal approach speed n . g = -eps |g_t| at the contact
            n, ca, cb = contact_geometry(sa, a_t, sb, b_t)
            g = contact_velocity(a_t, b_t, ca, cb)
            gn = float(g @ n)
            gt = math.hypot(*(g - gn * n))
            eps = draw(st.sampled_from([-1.0, 1.0])) * draw(
                st.just(0.0) | gst.reals(-12.0, -2.0).map(lambda x: 10.0 ** x))
            b_t = Body(b_t.position, b_t.velocity + (gn + eps * gt) * n, b_t.angle,
                       b_t.angular_velocity)
        b0 = b_t.moved(-tau)
    elif kind == "overlap":  # pushed into a along the normal, approaching or receding
        b_t = _touching(draw, sa, a0, sb, vb)
        n, _, _ = contact_geometry(sa, a0, sb, b_t)
        depth = draw(st.just(1e-14) | gst.reals(0.0, 0.3)) * min(
            np.min(sa.disks()[1]), np.min(sb.disks()[1]))
        b0 = Body(b_t.position + depth * n, b_t.velocity, b_t.angle, b_t.angular_velocity)
    else:  # "recede": bounding circles apart and separating, never touching (at rest
        # relative to each other, a search to t_max = inf would never end: the window
        # of the kernel's reach, which can exceed the bounding circles', is endless)
        u = _unit(draw(gst.angles()))
        v = draw(gst.reals(0.1, SPEED)) * u + draw(gst.reals(-SPEED, SPEED)) * np.array(
            [-u[1], u[0]])
        b0 = Body(a0.position - (reach + draw(gst.reals(1e-3, 2.0))) * u, a0.velocity - v,
                  draw(gst.angles()), draw(gst.spins(SPIN)))
    r = a0.position - b0.position
    v = a0.velocity - b0.velocity
    return [r[0], r[1], v[0], v[1], b0.angle, b0.angular_velocity]


def _single(pa, pb, tha, wa, row, t_max):
    return fused_time_to_contact(pa, pb, row[1], row[2], row[3], row[4], tha, wa, row[5],
                                 row[6], t_max)


@st.composite
def candidate_sets(draw):
    """(pa, pb, tha, wa, cand, n_cand, t_max): 1 to 40 rows of mixed kinds, column 0 a
    lower bound of each row's contact (or <= 0), columns 7 and 8 the caller's, and a
    few rows past n_cand that must be ignored."""
    sa = draw(shapes)
    sb = draw(st.just(sa) | shapes)
    # body a: spinning, not spinning (rows with wb = 0 then do not rotate) or spinning
    # so slowly that the bound F2 underflows
    wa = draw(gst.spins(SPIN) | st.sampled_from([0.0, 1e-170]))
    a0 = Body([0.0, 0.0], draw(gst.vectors(SPEED)), draw(gst.angles()), wa)
    n_cand = draw(st.integers(1, 40))
    rows = [_partner(draw, sa, a0, sb, draw(st.sampled_from(KINDS))) for _ in range(n_cand)]
    pa, pb = sa.params(), sb.params()
    t_max = draw(st.just(math.inf) | st.just(0.0) | gst.reals(0.0, 3.0))
    cand = np.empty((n_cand + 3, 9))
    # (a graze can end up slower; then a disk on a's axis can roll on one of b's for a
    # long time, which the search crawls through in its smallest step)
    assume(all(math.hypot(row[2], row[3]) >= 0.05 for row in rows))
    for r, row in enumerate(rows):
        t_ref = _single(pa, pb, a0.angle, wa, [0.0] + row, t_max)
        if math.isfinite(t_ref):
            low = draw(st.sampled_from([-1.0, 0.0, t_ref]) | gst.reals(0.0, 1.0).map(
                lambda u: u * t_ref) | gst.reals(-10.0, 0.0))
        else:  # any bound holds
            low = draw(st.sampled_from([-1.0, 0.0, math.inf]) | gst.reals(-10.0, 10.0))
        cand[r, :7] = [low] + row
        if r == 0 and math.isfinite(t_ref) and draw(st.booleans()):
            t_max = t_ref  # a horizon equal to a contact time
    cand[:, 7:] = np.array(draw(st.lists(gst.reals(-1e3, 1e3), min_size=2 * len(cand),
                                         max_size=2 * len(cand)))).reshape(-1, 2)
    cand[n_cand:, :7] = [-1.0, 0.1, 0.0, -1.0, 0.0, 0.0, 1.0]  # touching now: ignored
    return pa, pb, a0.angle, wa, cand, n_cand, t_max


def _check(pa, pb, tha, wa, cand, n_cand, t_max):
    before = cand.copy()
    work = np.full((len(cand), BATCH_WORK_COLS), np.nan)  # garbage: the kernel sets it up
    k, t = fused_earliest_contact(pa, pb, tha, wa, cand, n_cand, t_max, work)
    assert np.array_equal(cand, before), "cand was changed"
    ref = np.array([_single(pa, pb, tha, wa, cand[r], t_max) for r in range(n_cand)])
    if not np.isfinite(ref).any():
        assert (k, t) == (-1, math.inf)
        return k, t, work
    assert 0 <= k < n_cand
    assert t == ref[k] and t == ref.min(), (k, t, ref[k], ref.min())
    assert 0.0 <= t <= t_max
    return k, t, work


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(case=candidate_sets())
def test_earliest_contact_is_the_smallest_single_kernel_time(case):
    _check(*case)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(shape=shapes, tha=gst.angles(), wa=gst.spins(SPIN), data=st.data())
def test_nothing_touches(shape, tha, wa, data):
    """Only receding rows (and none at all): (-1, inf)."""
    a0 = Body([0.0, 0.0], [0.0, 0.0], tha, wa)
    n_cand = data.draw(st.integers(0, 12))
    cand = np.zeros((max(n_cand, 1), 9))
    for r in range(n_cand):
        cand[r, 1:7] = _partner(data.draw, shape, a0, shape, "recede")
    work = np.zeros((len(cand), BATCH_WORK_COLS))
    p = shape.params()
    assert fused_earliest_contact(p, p, tha, wa, cand, n_cand, math.inf, work) == (
        -1, math.inf)


def _hand_built():
    """Two approaching dumbbells (reach 2): row 0 from 5 away, row 1 from 3.5 away."""
    cand = np.zeros((2, 9))
    #            t_in  rx    ry    vx   vy   thb  wb    j     ky
    cand[0] = [3.0, -5.0, 0.0, 1.0, 0.0, 0.3, -0.3, 17.0, 0.0]
    cand[1] = [1.5, 0.0, -3.5, 0.0, 1.0, 1.2, -0.3, 42.0, -1.0]
    return gf.FusedDisks.dumbbell(1.0).params(), cand


def test_hand_built_earlier_candidate_wins():
    p, cand = _hand_built()
    work = np.zeros((2, BATCH_WORK_COLS))
    k, t = fused_earliest_contact(p, p, 0.1, 0.5, cand, 2, math.inf, work)
    assert k == 1 and 1.5 <= t <= 2.5
    assert t == _single(p, p, 0.1, 0.5, cand[1], math.inf)
    assert _single(p, p, 0.1, 0.5, cand[0], math.inf) > 3.0
    assert work[0, W_STEPS] == 0  # row 0 (bound 3.0 > t) was never searched
    # a horizon before both contacts: nothing
    assert fused_earliest_contact(p, p, 0.1, 0.5, cand, 2, 1.0, work) == (-1, math.inf)
    # without row 1, row 0; the work array is set up afresh on every call
    k, t = fused_earliest_contact(p, p, 0.1, 0.5, cand, 1, math.inf, work)
    assert k == 0 and t == _single(p, p, 0.1, 0.5, cand[0], math.inf)


@pytest.mark.parametrize("wa, wb", [(0.0, 0.0), (1e-170, 0.0), (0.0, 1e-170)])
def test_rows_without_rotation(wa, wb):
    """Spin-free rows (and rows whose bound F2 underflows) take the exact quadratic
    root, as the single kernel does."""
    p, cand = _hand_built()
    cand[:, 6] = wb
    work = np.zeros((2, BATCH_WORK_COLS))
    k, t = fused_earliest_contact(p, p, 0.1, wa, cand, 2, math.inf, work)
    assert k == 1 and t == _single(p, p, 0.1, wa, cand[1], math.inf)
    assert work[:, W_STEPS].sum() == 0


def test_fused_kernels_offer_the_batched_search():
    assert FUSED_KERNELS.earliest_contact is fused_earliest_contact
    assert gf.Disk().kernels().earliest_contact is None


@settings(max_examples=60, deadline=None)
@given(sa=st.one_of(shapes, gst.disks()), sb=st.one_of(shapes, gst.disks()))
def test_parameter_tail_is_the_disk_pair_extremes(sa, sb):
    """The kernels read max |o|, max D and min D from the end of params(); the sigma
    extremes built from them equal the maxima and minima over disk pairs bit for bit."""
    from granflow.shapes.fused_disks import _extents
    (oa, da), (ob, db) = sa.disks(), sb.disks()
    arm = [max(max(math.sqrt(x * x + y * y) for x, y in o), 0.0) for o in (oa, ob)]
    sigmas = [0.5 * (p + q) for p in da for q in db]
    assert _extents(sa.params(), sb.params()) == (arm[0], arm[1], max(sigmas),
                                                 min(sigmas))
