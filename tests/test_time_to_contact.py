"""``time_to_contact`` against brute force, and its symmetries (requirement 2).

Brute force (granflow.testing.brute_force_time_to_contact): the gap kernel sampled at
20001 equally spaced times of [0, t_max] on the freely moving bodies, the first sample
deeper than 1e-11 bracketed with the one before and bisected to one ulp of time.

Tolerances.
* At its root the engine stops once f = |d|^2 - sigma^2 <= 1e-12 sigma^2 while
  approaching (shapes/disk_pair.py), i.e. gap <= 5e-13 sigma, approached from above
  by steps that provably skip no root; so GAP_TOL = 1e-11 (sigma <= 3 here, plus
  rounding of |d| for |d| ~ 10) bounds |gap| there.
* Times: a gap tolerance dg moves a root by dg / |slope| (slope = d gap / dt at the
  root, measured by a central difference), plus rounding of t (1e-12 relative).
  Roots with |slope| below 1e-3 (tangential passes) only get the gap checks.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import granflow as gf
from granflow.contact import Body, gap, time_to_contact
from granflow.testing import brute_force_time_to_contact
from granflow.testing import strategies as gst
from granflow.testing.contract import gaps_along

GAP_TOL = 1e-11
SETTINGS = settings(max_examples=150, deadline=None)
rotating = st.one_of(gst.dumbbells(), gst.fused_disks(k=st.integers(2, 3)))


def _slope(sa, a, sb, b, t, h=1e-7):
    lo = max(t - h, 0.0)
    g = gaps_along(sa, a, sb, b, [lo, t + h])
    return (g[1] - g[0]) / (t + h - lo)


def _time_tol(sa, a, sb, b, t):
    """Tolerance on a root at t: 1e-12 relative plus 2 GAP_TOL / |slope| (inf if grazing)."""
    s = abs(_slope(sa, a, sb, b, t))
    return math.inf if s < 1e-3 else 1e-12 * (1.0 + t) + 2.0 * GAP_TOL / s


def _check_is_contact(sa, a, sb, b, t):
    """t is a true first touching: gap ~ 0 there and no overlap before it (sampled)."""
    g = gap(sa, a.moved(t), sb, b.moved(t))
    assert -GAP_TOL <= g <= GAP_TOL, f"predicted contact at t = {t} has gap {g:.3e}"
    if t > 0.0:
        t_first, gmin = brute_force_time_to_contact(sa, a, sb, b, t, samples=4001)
        assert gmin >= -GAP_TOL, f"overlap {gmin:.3e} before the predicted contact {t}"


@SETTINGS
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0))
def test_time_to_contact_matches_brute_force(pair, t_max):
    sa, a, sb, b = pair
    t_e = time_to_contact(sa, a, sb, b, t_max)
    t_b, gmin = brute_force_time_to_contact(sa, a, sb, b, t_max)
    if math.isfinite(t_e):
        assert 0.0 <= t_e <= t_max
        _check_is_contact(sa, a, sb, b, t_e)
    if math.isfinite(t_b):
        # the sampled overlap is real (deeper than 1e-11): the engine must see it, and
        # its root must be the earliest, never after the brute-force crossing
        assert math.isfinite(t_e), f"missed the contact at t = {t_b} (depth {gmin:.3e})"
        assert t_e <= t_b + 1e-12 * (1.0 + t_b) + 2.0 * GAP_TOL / max(
            abs(_slope(sa, a, sb, b, t_b)), 1e-300)
        # and not earlier, unless it found an overlap shorter than the sampling step
        # (then _check_is_contact above already proved it is a real contact)
        if t_e < t_b - _time_tol(sa, a, sb, b, t_b):
            ts = np.linspace(t_e, min(t_e + 2.0 * t_max / 20000, t_max), 2001)
            assert gaps_along(sa, a, sb, b, ts).min() < 0.0, \
                f"engine root {t_e} earlier than brute force {t_b} with no overlap after it"


@SETTINGS
@given(pair=gst.near_grazing_pairs(shape_a=None))
def test_near_grazing_contact_is_found(pair):
    """Touch at tau by construction, approaching at only eps |g| (eps in [1e-6, 1e-2])."""
    sa, a, sb, b, tau, eps = pair
    t_e = time_to_contact(sa, a, sb, b, 2.0 * tau)
    assert math.isfinite(t_e), f"grazing contact at tau = {tau} (eps = {eps:.2e}) missed"
    # never later than the constructed contact: rounding of the rewound positions
    # (~1e-14) over the approach speed (>= 1e-6 x 0.1)
    assert t_e <= tau * (1.0 + 1e-12) + 1e-7
    _check_is_contact(sa, a, sb, b, t_e)


@settings(max_examples=100, deadline=None)
@given(pair=gst.receding_pairs(shape_a=None), t_max=gst.reals(0.1, 100.0))
def test_never_touching_pair(pair, t_max):
    sa, a, sb, b = pair
    assert time_to_contact(sa, a, sb, b, t_max) == math.inf


@settings(max_examples=100, deadline=None)
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0),
       frac=gst.reals(0.0, 1.0))
def test_time_shift_invariance(pair, t_max, frac):
    sa, a, sb, b = pair
    t1 = time_to_contact(sa, a, sb, b, t_max)
    s = frac * (t1 if math.isfinite(t1) else t_max)
    t2 = time_to_contact(sa, a.moved(s), sb, b.moved(s), t_max - s)
    if not math.isfinite(t1):
        assert t2 == math.inf or t_max - s - t2 <= 1e-9  # only a root at the very end
        return
    tol = _time_tol(sa, a, sb, b, t1)
    assume(math.isfinite(tol))
    assert math.isfinite(t2) and abs((t2 + s) - t1) <= tol + 1e-12 * s


def _check_same_root(sa, a, sb, b, t_max, t1, t2):
    if not (math.isfinite(t1) and math.isfinite(t2)):
        # both inf, or a root within tolerance of the window's end / approach threshold
        finite = t1 if math.isfinite(t1) else t2
        assert not math.isfinite(finite) or t_max - finite <= 1e-9 or \
            not math.isfinite(_time_tol(sa, a, sb, b, finite)), (t1, t2)
        return
    tol = _time_tol(sa, a, sb, b, t1)
    assert not math.isfinite(tol) or abs(t1 - t2) <= tol, (t1, t2, tol)


@SETTINGS
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0))
def test_swap_invariance(pair, t_max):
    sa, a, sb, b = pair
    _check_same_root(sa, a, sb, b, t_max, time_to_contact(sa, a, sb, b, t_max),
                     time_to_contact(sb, b, sa, a, t_max))


def _rotate_body(body, phi):
    c, s = math.cos(phi), math.sin(phi)
    rot = np.array([[c, -s], [s, c]])
    return Body(rot @ body.position, rot @ body.velocity, body.angle + phi,
                body.angular_velocity)


@SETTINGS
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0), phi=gst.angles())
def test_frame_rotation_invariance(pair, t_max, phi):
    sa, a, sb, b = pair
    _check_same_root(sa, a, sb, b, t_max, time_to_contact(sa, a, sb, b, t_max),
                     time_to_contact(sa, _rotate_body(a, phi), sb, _rotate_body(b, phi),
                                     t_max))


@settings(max_examples=100, deadline=None)
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0))
def test_disks_brute_force(pair, t_max):
    """Disks (exact quadratic root) against the same brute force."""
    sa, a, sb, b = pair
    d = gf.Disk(2.0 * sa.bounding_radius)
    assume(gap(d, a, d, b) > 1e-6)
    t_e = time_to_contact(d, a, d, b, t_max)
    t_b, _ = brute_force_time_to_contact(d, a, d, b, t_max)
    assert math.isfinite(t_e) == math.isfinite(t_b) or \
        not math.isfinite(_time_tol(d, a, d, b, t_e if math.isfinite(t_e) else t_b))
    if math.isfinite(t_e) and math.isfinite(t_b):
        assert abs(t_e - t_b) <= _time_tol(d, a, d, b, t_b)


@pytest.mark.parametrize("spin", [1e-200, 1e-160])
def test_tiny_angular_velocity_at_rest(spin):
    """Bodies at rest with a vanishing spin: no contact, and no crash.

    The rotating search's bound f2 = 2 (V^2 + Dm A) underflows to 0 when the speed
    bound V = |v| + |w| |a| is below ~1e-154, and min_step = sqrt(2 f_tol / f2)
    divides by zero (found by hypothesis)."""
    db = gf.FusedDisks.dumbbell(1.0)
    a = Body([2.0, 0.0], [0.0, 0.0], 1.0, 0.0)
    b = Body([0.0, 0.0], [0.0, 0.0], 0.0, spin)
    assert time_to_contact(db, a, db, b, 1.0) == math.inf


def _pair_f_and_slope(sa, a, sb, b, ts):
    """f = |d|^2 - sigma^2 and f' = 2 d . d' of every disk pair (rows) of the freely
    moving bodies at the times ts (columns); d' = v_a + w_a x (R_a o) - v_b - w_b x
    (R_b o')."""
    ts = np.atleast_1d(np.asarray(ts, float))

    def disks(shape, body):
        th = body.angle + body.angular_velocity * ts
        c, s = np.cos(th), np.sin(th)
        for o, dia in zip(shape.offsets, np.broadcast_to(shape.diameters,
                                                         len(shape.offsets))):
            r = np.stack([c * o[0] - s * o[1], s * o[0] + c * o[1]])
            pos = body.position[:, None] + body.velocity[:, None] * ts + r
            vel = body.velocity[:, None] + body.angular_velocity * np.stack([-r[1], r[0]])
            yield pos, vel, dia

    f, fp = [], []
    for pa, va, da in disks(sa, a):
        for pb, vb, db in disks(sb, b):
            d, dv, sigma = pa - pb, va - vb, 0.5 * (da + db)
            f.append((d * d).sum(axis=0) - sigma * sigma)
            fp.append(2.0 * (d * dv).sum(axis=0))
    return np.array(f), np.array(fp)


# about one drawn configuration in seven has every overlapping disk pair receding
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(shape=gst.dumbbells(min_aspect=0.2), b=gst.bodies(extent=1.0, spin=6.0),
       dist=gst.reals(0.0, 0.5), phi=gst.angles(), speed=gst.reals(0.05, 3.0),
       wa=gst.spins(6.0), tha=gst.angles())
def test_deep_overlap_receding_is_stepped_not_crawled(shape, b, dist, phi, speed, wa, tha):
    """Bodies overlapping deeply (as a fixed-step Retrospective leaves them) and
    receding: the first time some disk pair overlaps and approaches is found, as
    sampled by brute force on f and f' of every disk pair. (The search used to crawl
    through the overlap in its smallest step, ~1e-6: minutes per call.)"""
    u = np.array([math.cos(phi), math.sin(phi)])
    a = Body(b.position + dist * shape.diameters.min() * u, b.velocity + speed * u, tha,
             wa)
    f0, fp0 = _pair_f_and_slope(shape, a, shape, b, 0.0)
    assume(f0.min() < -0.05 * shape.diameters.min() ** 2)  # some pair deep inside
    assume(np.all(fp0[f0 <= 0.0] > 1e-3))                   # every overlapping pair receding
    t_max = 2.0
    t_e = time_to_contact(shape, a, shape, b, t_max)
    ts = np.linspace(0.0, t_max, 4001)
    f, fp = _pair_f_and_slope(shape, a, shape, b, ts)
    hits = ts[np.any((f <= 0.0) & (fp < 0.0), axis=0)]
    if math.isfinite(t_e):
        # a contact or an approaching overlap there, and none sampled before it
        fe, fpe = _pair_f_and_slope(shape, a, shape, b, t_e)
        assert np.any((fe <= 1e-10) & (fpe < 0.0)), (fe, fpe)
        assert len(hits) == 0 or hits[0] >= t_e - ts[1]
    else:
        assert len(hits) == 0, f"missed the approaching overlap at t = {hits[0]}"
