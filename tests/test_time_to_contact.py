"""``time_to_contact`` against independent references, and its symmetries (requirement 2).

References. Disks: the closed-form root of |r + v t| = sigma, computed here in
60-digit decimal arithmetic from the exact binary inputs (``_disk_reference``).
Other shapes: brute force (granflow.testing.brute_force_time_to_contact): the gap
kernel sampled at 20001 equally spaced times of [0, t_max] on the freely moving
bodies, the first sample deeper than GAP_TOL bracketed with the one before and
bisected.

Tolerances.
* At its root the engine stops once f = |d|^2 - sigma^2 <= 1e-12 sigma^2 while
  approaching (shapes/disk_pair.py), i.e. gap <= 5e-13 sigma, approached from above
  by steps that provably skip no root; so GAP_TOL = 1e-11 (sigma <= 3 here, plus
  rounding of |d| for |d| ~ 10) bounds |gap| there, and the engine's root can be no
  later than the first time the gap is below -GAP_TOL. Those two bounds need no
  slope, so grazing roots are checked like any other (``_check_against_reference``).
* Times of roots with a clear slope (|d gap / dt| >= 1e-3, central difference): a
  gap tolerance dg moves a root by dg / |slope|, plus rounding of t (1e-12 relative).
* Disks against the closed form: relative 1e-9 plus the rounding of the kernel's
  double-precision arithmetic propagated through the root (``_disk_reference``).
"""

import math
from decimal import Decimal, localcontext

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import granflow as gf
from granflow.contact import Body, gap, time_to_contact
from granflow.shapes.disk_pair import APPROACH_TOL
from granflow.testing import brute_force_time_to_contact
from granflow.testing import strategies as gst
from granflow.testing.contract import gaps_along

GAP_TOL = 1e-11
EPS = np.finfo(float).eps
SETTINGS = settings(max_examples=150, deadline=None)
rotating = st.one_of(gst.dumbbells(), gst.fused_disks(k=st.integers(2, 3)))


def _slope(sa, a, sb, b, t, h=1e-7):
    lo = max(t - h, 0.0)
    g = gaps_along(sa, a, sb, b, [lo, t + h])
    return (g[1] - g[0]) / (t + h - lo)


def _grazing(sa, a, sb, b, t):
    """The gap's slope at t is too small (< 1e-3) for a time tolerance dg / |slope|."""
    return abs(_slope(sa, a, sb, b, t)) < 1e-3


def _time_tol(sa, a, sb, b, t):
    """Tolerance on a root at t with a clear slope: 1e-12 relative plus
    2 GAP_TOL / |slope| (grazing roots go to _check_against_reference instead)."""
    return 1e-12 * (1.0 + t) + 2.0 * GAP_TOL / abs(_slope(sa, a, sb, b, t))


def _check_is_contact(sa, a, sb, b, t):
    """t is a true first touching: gap ~ 0 there and no overlap before it (sampled)."""
    g = gap(sa, a.moved(t), sb, b.moved(t))
    assert -GAP_TOL <= g <= GAP_TOL, f"predicted contact at t = {t} has gap {g:.3e}"
    if t > 0.0:
        t_first, gmin = brute_force_time_to_contact(sa, a, sb, b, t, samples=4001)
        assert gmin >= -GAP_TOL, f"overlap {gmin:.3e} before the predicted contact {t}"


def _first_deep_overlap(sa, a, sb, b, t_max, samples=20001):
    """First time the gap is below -GAP_TOL (sampled, then bisected on that level), inf
    if no sample is; and the smallest sampled gap."""
    ts = np.linspace(0.0, t_max, samples)
    gs = gaps_along(sa, a, sb, b, ts)
    below = np.flatnonzero(gs < -GAP_TOL)
    if len(below) == 0:
        return math.inf, float(gs.min())
    k = int(below[0])
    if k == 0:
        return 0.0, float(gs.min())
    lo, hi = float(ts[k - 1]), float(ts[k])
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            return hi, float(gs.min())
        if gaps_along(sa, a, sb, b, [mid])[0] < -GAP_TOL:
            hi = mid
        else:
            lo = mid


def _check_against_reference(sa, a, sb, b, t_max, t_e):
    """The engine's answer t_e (inf: none) on [0, t_max] against brute force, for any
    root, grazing or not: a finite t_e is a contact (|gap| <= GAP_TOL, no overlap
    before it), and wherever the reference finds the bodies overlapping by more than
    GAP_TOL the engine has a root no later than that (a miss must be a miss)."""
    if math.isfinite(t_e):
        assert 0.0 <= t_e <= t_max
        _check_is_contact(sa, a, sb, b, t_e)
    t_deep, gmin = _first_deep_overlap(sa, a, sb, b, t_max)
    if math.isfinite(t_deep):
        assert math.isfinite(t_e), f"missed the contact at t = {t_deep} (depth {gmin:.3e})"
        assert t_e <= t_deep * (1.0 + 1e-12) + 1e-12, \
            f"root {t_e} after the gap fell below -{GAP_TOL} at {t_deep}"


@SETTINGS
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0))
def test_time_to_contact_matches_brute_force(pair, t_max):
    sa, a, sb, b = pair
    t_e = time_to_contact(sa, a, sb, b, t_max)
    _check_against_reference(sa, a, sb, b, t_max, t_e)
    t_b, _ = brute_force_time_to_contact(sa, a, sb, b, t_max)
    if math.isfinite(t_b) and not _grazing(sa, a, sb, b, t_b):
        # a root with a clear slope: the same root as the reference's zero crossing,
        # unless the engine found an earlier overlap shorter than the sampling step
        # (then _check_against_reference proved it a real contact)
        assert t_e <= t_b + _time_tol(sa, a, sb, b, t_b)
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
    a2, b2 = a.moved(s), b.moved(s)
    t2 = time_to_contact(sa, a2, sb, b2, t_max - s)
    if not math.isfinite(t1):
        assert t2 == math.inf or t_max - s - t2 <= 1e-9  # only a root at the very end
        return
    if _grazing(sa, a, sb, b, t1):
        # no time tolerance from the slope: both answers against the reference
        _check_against_reference(sa, a, sb, b, t_max, t1)
        _check_against_reference(sa, a2, sb, b2, t_max - s, t2)
        return
    tol = _time_tol(sa, a, sb, b, t1)
    assert math.isfinite(t2) and abs((t2 + s) - t1) <= tol + 1e-12 * s


def _check_same_root(sa, a, sb, b, t_max, t1, t2, other):
    """t1 (of a, b) and t2 (of the transformed pair ``other``) are the same root;
    grazing roots, and a root on only one side (at the window's end), are each
    checked against the reference instead."""
    if math.isfinite(t1) and math.isfinite(t2) and not _grazing(sa, a, sb, b, t1):
        tol = _time_tol(sa, a, sb, b, t1)
        assert abs(t1 - t2) <= tol, (t1, t2, tol)
        return
    if math.isfinite(t1) != math.isfinite(t2):
        finite = t1 if math.isfinite(t1) else t2
        assert t_max - finite <= 1e-9 or _grazing(sa, a, sb, b, finite), (t1, t2)
    _check_against_reference(sa, a, sb, b, t_max, t1)
    _check_against_reference(*other, t_max, t2)


@SETTINGS
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0))
def test_swap_invariance(pair, t_max):
    sa, a, sb, b = pair
    _check_same_root(sa, a, sb, b, t_max, time_to_contact(sa, a, sb, b, t_max),
                     time_to_contact(sb, b, sa, a, t_max), (sb, b, sa, a))


def _rotate_body(body, phi):
    c, s = math.cos(phi), math.sin(phi)
    rot = np.array([[c, -s], [s, c]])
    return Body(rot @ body.position, rot @ body.velocity, body.angle + phi,
                body.angular_velocity)


@SETTINGS
@given(pair=gst.free_pairs(shape_a=None), t_max=gst.reals(0.2, 4.0), phi=gst.angles())
def test_frame_rotation_invariance(pair, t_max, phi):
    sa, a, sb, b = pair
    ar, br = _rotate_body(a, phi), _rotate_body(b, phi)
    _check_same_root(sa, a, sb, b, t_max, time_to_contact(sa, a, sb, b, t_max),
                     time_to_contact(sa, ar, sb, br, t_max), (sa, ar, sb, br))


def _disk_reference(da, db, a, b):
    """The earliest root of |r + v t| = sigma (t >= 0) for disks of diameters da, db,
    in closed form from the exact binary inputs (60 decimal digits: exact enough that
    only the kernel's rounding is left), with the rounding bounds of the kernel's
    double-precision evaluation.

    Returns a dict: t (the root, inf if none), t_min = -b / v^2 (closest approach), b =
    r . v, disc = b^2 - v^2 c (c = |r|^2 - sigma^2 > 0: drawn apart) and the bounds
    b_tol, disc_tol, t_tol of the kernel's rounding of b, disc and t. Its inputs r =
    p_a - p_b, v = v_a - v_b, sigma are rounded to EPS x (length scale L = |r| +
    sigma + |p_a| + |p_b|, speed scale V = |v| + |v_a| + |v_b|), so b, c, v^2 carry up
    to 4 EPS L V, 4 EPS L^2, 4 EPS V^2 and disc 64 EPS L^2 V^2 (a wide margin over
    these few products); propagated through t = c / (-b + sqrt(disc)), t carries
    4 EPS L^2 / c + (b_tol + disc_tol / (2 sqrt(disc))) / (-b + sqrt(disc)) relative,
    counted 4 times over, plus the test's 1e-9 relative."""
    with localcontext() as ctx:
        ctx.prec = 60
        pa, pb = [Decimal(float(x)) for x in a.position], [Decimal(float(x)) for x in b.position]
        ua, ub = [Decimal(float(x)) for x in a.velocity], [Decimal(float(x)) for x in b.velocity]
        r = [pa[0] - pb[0], pa[1] - pb[1]]
        v = [ua[0] - ub[0], ua[1] - ub[1]]
        sigma = (Decimal(float(da)) + Decimal(float(db))) / 2
        bb = r[0] * v[0] + r[1] * v[1]
        v2 = v[0] * v[0] + v[1] * v[1]
        c = r[0] * r[0] + r[1] * r[1] - sigma * sigma
        disc = bb * bb - v2 * c
        assert c > 0  # the pairs are drawn apart
        big_l = (math.hypot(*(a.position - b.position)) + float(sigma)
                 + math.hypot(*a.position) + math.hypot(*b.position))
        big_v = (math.hypot(*(a.velocity - b.velocity)) + math.hypot(*a.velocity)
                 + math.hypot(*b.velocity))
        out = {"b": float(bb), "disc": float(disc), "t_min": float(-bb / v2),
               "b_tol": 4.0 * EPS * big_l * big_v,
               "disc_tol": 64.0 * EPS * big_l ** 2 * big_v ** 2, "t": math.inf,
               "t_tol": math.inf}
        if bb < 0 and disc > 0:
            root = -bb + disc.sqrt()
            t = float(c / root)
            rel = (4.0 * EPS * big_l ** 2 / float(c) + (
                out["b_tol"] + out["disc_tol"] / (2.0 * math.sqrt(float(disc)))) / float(root))
            out["t"], out["t_tol"] = t, 1e-9 * t + 4.0 * rel * t
        return out


def _check_disk_root(da, db, a, b, t_max):
    """The kernel's answer against ``_disk_reference``:
    * receding (b > b_tol) or a clear miss (disc < -disc_tol): inf;
    * a clear hit (disc > disc_tol): the reference root within t_tol, or inf only if
      the root is past t_max or its normal speed sqrt(disc) / sigma is below twice
      APPROACH_TOL |v| (the kernel declares approach only above it);
    * disc within rounding of 0 (a tangential pass): inf, or a root that is the
      reference's double root t_min within the kernel's rounding, sqrt(2 disc_tol) / v^2
      (plus 1e-9 relative)."""
    sa, sb = gf.Disk(da), gf.Disk(db)
    t_e = time_to_contact(sa, a, sb, b, t_max)
    ref = _disk_reference(da, db, a, b)
    sigma = 0.5 * (da + db)
    v = math.hypot(*(a.velocity - b.velocity))
    if ref["b"] > ref["b_tol"] or ref["disc"] < -ref["disc_tol"]:
        assert t_e == math.inf, f"no contact ({ref}), the kernel says {t_e!r}"
    elif ref["disc"] > ref["disc_tol"]:
        t, t_tol = ref["t"], ref["t_tol"]
        if math.isfinite(t_e):
            assert abs(t_e - t) <= t_tol, f"root {t_e!r}, reference {t!r} +- {t_tol:.3e}"
        else:
            slow = math.sqrt(ref["disc"]) / sigma <= 2.0 * APPROACH_TOL * v
            assert t > t_max - t_tol or slow, f"missed the contact at {t!r} ({ref})"
    elif math.isfinite(t_e):
        t_min = ref["t_min"]
        assert abs(t_e - t_min) <= 1e-9 * t_min + math.sqrt(2.0 * ref["disc_tol"]) / v ** 2, \
            f"tangential pass at {t_min!r}: root {t_e!r} ({ref})"
    return t_e, ref


def _disk_pair(draw, grazing):
    da, db = draw(gst.reals(0.2, 3.0)), draw(gst.reals(0.2, 3.0))
    sigma = 0.5 * (da + db)
    b = Body(draw(gst.vectors(5.0)), draw(gst.vectors(2.0)))
    phi = draw(gst.angles())
    u = np.array([math.cos(phi), math.sin(phi)])      # direction of relative motion
    speed = draw(gst.reals(0.05, 3.0))
    if grazing:  # impact parameter sigma (1 + delta): near-misses and near-hits
        delta = draw(st.sampled_from([-1.0, 1.0])) * 10.0 ** draw(gst.reals(-15.0, -2.0))
        r = (-draw(gst.reals(1.2 * sigma, 6.0)) * u
             + sigma * (1.0 + delta) * np.array([-u[1], u[0]]))
    else:
        psi = draw(gst.angles())
        r = draw(gst.reals(sigma * (1.0 + 1e-6), sigma + 6.0)) * np.array(
            [math.cos(psi), math.sin(psi)])
    a = Body(b.position + r, b.velocity + speed * u)
    assume(gap(gf.Disk(da), a, gf.Disk(db), b) > 1e-9 * sigma)
    return da, db, a, b


@st.composite
def disk_pairs(draw):
    return _disk_pair(draw, draw(st.booleans()))


@settings(max_examples=300, deadline=None)
@given(pair=disk_pairs(), t_max=gst.reals(0.2, 6.0))
def test_disks_match_the_closed_form_root(pair, t_max):
    """Disks: the kernel's root is the closed-form one to 1e-9 (plus its rounding),
    for random pairs and for grazing ones (impact parameter within 1e-15..1e-2 of
    sigma): a clear miss is a miss, a clear hit is found at the reference time, and
    a hit the kernel reports in the rounding band is the reference's double root."""
    da, db, a, b = pair
    _check_disk_root(da, db, a, b, t_max)


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
@pytest.mark.parametrize("overlap", [1e-12, 1e-6, 0.1])
def test_overlapping_pairs_touch_now_if_and_only_if_approaching(shape, overlap):
    """The stable rule by hand: overlapping (centres reach - overlap apart, dumbbells tip
    to tip and not spinning) and approaching is a contact now, t = 0; overlapping and
    receding is none (a receding pair never comes back here: inf)."""
    reach = 1.0 + (1.0 if type(shape).rotating else 0.0)
    b = Body([0.0, 0.0], [0.0, 0.0])
    closing = Body([reach - overlap, 0.0], [-1.0, 0.3])
    opening = Body([reach - overlap, 0.0], [1.0, 0.3])
    assert time_to_contact(shape, closing, shape, b, 5.0) == 0.0
    assert time_to_contact(shape, opening, shape, b, 5.0) == math.inf


def test_disk_roots_by_hand():
    """Head-on at relative speed 2 from centre distance 3: sigma = 1 is reached at
    t = (3 - 1) / 2 = 1 exactly; with impact parameter 0.6 at t = (3 - 0.8) / 2 = 1.1
    (Pythagoras: sqrt(1 - 0.36) = 0.8); passing at 1 + 1e-9 misses."""
    d = gf.Disk(1.0)
    t = time_to_contact(d, Body([3.0, 0.0], [-1.0, 0.0]), d, Body([0.0, 0.0], [1.0, 0.0]), 5.0)
    assert t == pytest.approx(1.0, rel=1e-15)
    t = time_to_contact(d, Body([3.0, 0.6], [-1.0, 0.0]), d, Body([0.0, 0.0], [1.0, 0.0]), 5.0)
    assert t == pytest.approx(1.1, rel=1e-14)
    assert time_to_contact(d, Body([3.0, 1.0 + 1e-9], [-2.0, 0.0]), d,
                           Body([0.0, 0.0], [0.0, 0.0]), 5.0) == math.inf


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
