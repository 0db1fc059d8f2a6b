"""Contract checks for shapes and collision rules (for granflow and plugin authors).

One line each, raising ``AssertionError`` with a description of the first violation:

    from granflow.testing import check_rule_conservation, check_shape_contact
    check_rule_conservation(MyRule(...), gf.FusedDisks.dumbbell(0.5))
    check_shape_contact(MyShape(...))

``check_collision`` also checks the law a rule declares (``CollisionRule.smooth``:
the impulse is along n; ``CollisionRule.normal_restitution``: n . g' = -e n . g with
the e the rule promises) against its compiled kernel; a rule that declares no law
gets the conservation checks only.

The building blocks are public too: ``touching_pair`` (two bodies in contact, built
exactly for disk unions and by bisection on the shape's ``gap`` for any other shape),
``apply_impulse`` (one collision applied exactly as the engine does),
``collision_invariants`` (momentum, angular momentum, energy before and after),
``brute_force_time_to_contact`` (dense sampling of the gap plus bisection, the
independent reference for a shape's ``time_to_contact`` kernel) and, for whole runs,
``check_logged_restitution`` (the restitution law on a ``CollisionLog``: the energy
each collision lost against the impulse it exchanged) with ``since_previous``.

Tolerances are multiples of the double precision unit roundoff EPS = 2^-52 times the
magnitude of the quantities involved; a correct kernel stays far below them and any
real error (a wrong arm, sign or factor) is of order one.
"""

import math

import numba as nb
import numpy as np

from ..contact import Body, contact_geometry, gap, pair_functions, time_to_contact
from ..shapes import Disk, FusedDisks

EPS = np.finfo(float).eps
# Every checked quantity is a sum of a handful (< 10) of products, each rounded once
# or twice; 64 EPS x the sum of the magnitudes bounds that with a wide margin.
ROUND = 64.0 * EPS


def _cross(a, b):
    """z component of a x b for 2-vectors."""
    return a[0] * b[1] - a[1] * b[0]


def _rot(theta, v):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _is_disk_union(shape):
    return isinstance(shape, (Disk, FusedDisks))


def gap_kernel(shape_a, shape_b):
    """The compiled gap(pa, pb, rx, ry, tha, thb) serving this pair of shapes."""
    if type(shape_a) is type(shape_b):
        return pair_functions(shape_a).gap
    if _is_disk_union(shape_a) and _is_disk_union(shape_b):
        return pair_functions(shape_a if isinstance(shape_a, FusedDisks) else shape_b).gap
    raise TypeError("bodies of different shape types have no common gap kernel")


# ---------------------------------------------------------------------------------
# building a touching configuration


def _union_contact_shift(shape_a, angle_a, shape_b, angle_b, pos_a, pos_b, u):
    """Largest s >= 0 such that a at pos_a + s u touches b (disk unions, exact).

    For every disk pair (p, q) the centre offset is c + s u; its largest root of
    |c + s u| = sigma is s+ (if the line meets the circle). Beyond max s+ every pair
    with a root is outside its contact circle and pairs without a root never touch,
    so at s* = max(0, max s+) the smallest gap is exactly the touching pair's, zero.
    """
    oa, da = shape_a.disks()
    ob, db = shape_b.disks()
    best = 0.0
    for p in range(len(da)):
        ap = pos_a + _rot(angle_a, oa[p])
        for q in range(len(db)):
            c = ap - (pos_b + _rot(angle_b, ob[q]))
            sigma = 0.5 * (da[p] + db[q])
            uc = float(u @ c)
            disc = uc * uc - float(c @ c) + sigma * sigma
            if disc >= 0.0:
                best = max(best, -uc + math.sqrt(disc))
    return best


def _bisect_contact(shape_a, angle_a, shape_b, body_b, u):
    """s with a at body_b.position + s u touching b, by marching and bisection of gap."""
    reach = shape_a.bounding_radius + shape_b.bounding_radius
    step = 1e-3 * reach
    s_hi = reach * (1.0 + 1e-9) + 1e-12

    def g(s):
        return gap(shape_a, Body(body_b.position + s * u, [0.0, 0.0], angle_a),
                   shape_b, body_b)

    s = s_hi
    while g(s - step) > 0.0:
        s -= step
        if s < -reach:
            raise ValueError("no contact found along this direction")
    lo, hi = s - step, s  # g(lo) <= 0 < g(hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if g(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def touching_pair(shape_a, shape_b, body_b, angle_a, normal, pair=(0, 0),
                  velocity_a=(0.0, 0.0), angular_velocity_a=0.0):
    """Body a (angle ``angle_a``) placed so that it touches ``body_b`` (gap 0).

    Disk unions: disk ``pair[0]`` of a is put in contact with disk ``pair[1]`` of b
    along the unit ``normal`` (from b into a), then a is moved further along the normal
    until no other disk pair overlaps (exact construction, see _union_contact_shift).
    Other shapes: a's centre on the ray from b's centre along ``normal``, at the
    outermost zero of the shape's gap (marching plus bisection).

    Parameters
    ----------
    shape_a, shape_b : Shape
    body_b : Body
        Where b is and how it moves.
    angle_a : float
        a's orientation (rad).
    normal : array_like
        Unit normal from b into a at the contact.
    pair : (int, int)
        Disk of a and disk of b that touch (disk unions). Default (0, 0).
    velocity_a : array_like
        a's velocity. Default (0, 0).
    angular_velocity_a : float
        a's spin. Default 0.

    Returns
    -------
    Body
        Body a, touching b.
    """
    u = np.asarray(normal, dtype=float)
    u = u / math.hypot(u[0], u[1])
    if _is_disk_union(shape_a) and _is_disk_union(shape_b):
        oa, da = shape_a.disks()
        ob, db = shape_b.disks()
        p, q = pair[0] % len(da), pair[1] % len(db)
        sigma = 0.5 * (da[p] + db[q])
        pos = (body_b.position + _rot(body_b.angle, ob[q]) + sigma * u
               - _rot(angle_a, oa[p]))
        pos = pos + _union_contact_shift(shape_a, angle_a, shape_b, body_b.angle, pos,
                                         body_b.position, u) * u
    else:
        pos = body_b.position + _bisect_contact(shape_a, angle_a, shape_b, body_b, u) * u
    return Body(pos, velocity_a, angle_a, angular_velocity_a)


# ---------------------------------------------------------------------------------
# one collision


def contact_velocity(body_a, body_b, ca, cb):
    """g = (v_a + w_a x ca) - (v_b + w_b x cb), the relative velocity of the contact points."""
    wa, wb = body_a.angular_velocity, body_b.angular_velocity
    return (body_a.velocity + wa * np.array([-ca[1], ca[0]])
            - body_b.velocity - wb * np.array([-cb[1], cb[0]]))


def apply_impulse(rule, shape_a, body_a, shape_b, body_b, since_a=math.inf,
                  since_b=math.inf):
    """The collision of two touching bodies, done as the engine does it.

    ``since_a``, ``since_b``: time since each body's previous collision (inf: none),
    handed to the kernel as the engine does. Returns (body_a', body_b', info) with
    info = dict(n, ca, cb, g, impulse, K) where K = 1/m_a + 1/m_b + (ca x n)^2/I_a +
    (cb x n)^2/I_b. Bodies whose shape does not rotate (disks) keep their angular
    velocity, as in the engine.
    """
    n, ca, cb = contact_geometry(shape_a, body_a, shape_b, body_b)
    g = contact_velocity(body_a, body_b, ca, cb)
    ima, imb = 1.0 / shape_a.mass, 1.0 / shape_b.mass
    iia, iib = 1.0 / shape_a.moment_of_inertia, 1.0 / shape_b.moment_of_inertia
    px, py = rule.kernels().impulse(rule.params(), ima, imb, iia, iib, n[0], n[1], ca[0],
                                    ca[1], cb[0], cb[1], g[0], g[1], float(since_a),
                                    float(since_b))
    P = np.array([px, py])
    wa = body_a.angular_velocity
    wb = body_b.angular_velocity
    if type(shape_a).rotating:
        wa = wa + _cross(ca, P) * iia
    if type(shape_b).rotating:
        wb = wb - _cross(cb, P) * iib
    a2 = Body(body_a.position, body_a.velocity + P * ima, body_a.angle, wa)
    b2 = Body(body_b.position, body_b.velocity - P * imb, body_b.angle, wb)
    k = ima + imb + _cross(ca, n) ** 2 * iia + _cross(cb, n) ** 2 * iib
    return a2, b2, {"n": n, "ca": ca, "cb": cb, "g": g, "impulse": P, "K": k}


def _energy(shape, body):
    return 0.5 * shape.mass * float(body.velocity @ body.velocity) + \
        0.5 * shape.moment_of_inertia * body.angular_velocity ** 2


def collision_invariants(shape_a, body_a, shape_b, body_b, origin=(0.0, 0.0)):
    """(momentum (2,), angular momentum about ``origin``, kinetic energy) of the pair,
    and the magnitude of each (sums of absolute values of their terms, for tolerances)."""
    o = np.asarray(origin, dtype=float)
    p = shape_a.mass * body_a.velocity + shape_b.mass * body_b.velocity
    p_mag = shape_a.mass * np.abs(body_a.velocity) + shape_b.mass * np.abs(body_b.velocity)
    terms = [shape_a.mass * _cross(body_a.position - o, body_a.velocity),
             shape_b.mass * _cross(body_b.position - o, body_b.velocity),
             shape_a.moment_of_inertia * body_a.angular_velocity,
             shape_b.moment_of_inertia * body_b.angular_velocity]
    ra = float(np.hypot(*(body_a.position - o)))
    rb = float(np.hypot(*(body_b.position - o)))
    l_mag = (shape_a.mass * ra * float(np.hypot(*body_a.velocity))
             + shape_b.mass * rb * float(np.hypot(*body_b.velocity))
             + sum(abs(t) for t in terms[2:]))
    e = _energy(shape_a, body_a) + _energy(shape_b, body_b)
    return p, sum(terms), e, p_mag, l_mag


def check_collision(rule, shape_a, body_a, shape_b, body_b, origin=(0.0, 0.0),
                    since_a=math.inf, since_b=math.inf):
    """Assert the conservation laws every collision rule must obey on this contact,
    and the law the rule declares.

    Conservation: linear momentum and angular momentum about ``origin`` unchanged (to
    rounding), no energy created, the bodies no longer approach at the contact
    (n . g' >= 0), and the energy change equals the formula the engine records,
    dE = P . g + 1/2 (|P|^2/m_a + |P|^2/m_b + (ca x P)^2/I_a + (cb x P)^2/I_b).
    Declared law: if ``rule.smooth``, P is along n; if ``rule.normal_restitution(n . g,
    since_a, since_b)`` returns an e (not None), n . g' = -e n . g (to rounding).

    Parameters
    ----------
    rule : CollisionRule
    shape_a, body_a, shape_b, body_b
        Two touching bodies (``touching_pair``), approaching at the contact.
    origin : array_like
        Point about which angular momentum is checked. Default (0, 0).
    since_a, since_b : float
        Time since each body's previous collision, as the kernel receives it.
        Default inf (none).

    Returns
    -------
    body_a, body_b : Body
        After the collision (as ``apply_impulse``).
    info : dict
        ``apply_impulse``'s, with ``"dE"`` and ``"e"`` (the declared e, or None).

    Raises
    ------
    AssertionError
        With the first violation.
    """
    a2, b2, info = apply_impulse(rule, shape_a, body_a, shape_b, body_b, since_a, since_b)
    p0, l0, e0, pm0, lm0 = collision_invariants(shape_a, body_a, shape_b, body_b, origin)
    p1, l1, e1, pm1, lm1 = collision_invariants(shape_a, a2, shape_b, b2, origin)
    P, n, ca, cb, g = info["impulse"], info["n"], info["ca"], info["cb"], info["g"]
    pmag = float(np.hypot(*P))
    where = (f"rule {rule!r}, shapes {shape_a!r} / {shape_b!r}, bodies {body_a!r}, "
             f"{body_b!r}, impulse {P.tolist()}")
    assert float(g @ n) < 0.0, f"test set-up: bodies not approaching ({where})"
    tol_p = ROUND * (pm0 + pm1 + 2.0 * np.abs(P))
    assert np.all(np.abs(p1 - p0) <= tol_p), \
        f"linear momentum changed by {(p1 - p0).tolist()} (tolerance {tol_p.tolist()}); {where}"
    o = np.asarray(origin, dtype=float)
    arm = (float(np.hypot(*(body_a.position - o))) + float(np.hypot(*(body_b.position - o)))
           + float(np.hypot(*ca)) + float(np.hypot(*cb)))
    tol_l = ROUND * (lm0 + lm1 + 2.0 * arm * pmag)
    assert abs(l1 - l0) <= tol_l, \
        f"angular momentum about {o.tolist()} changed by {l1 - l0:.3e} (tolerance {tol_l:.3e}); {where}"
    tol_e = ROUND * (e0 + e1)
    assert e1 <= e0 + tol_e, f"collision created energy {e1 - e0:.3e} (tolerance {tol_e:.3e}); {where}"
    g1 = contact_velocity(a2, b2, ca, cb)
    gmag = (float(np.hypot(*a2.velocity)) + float(np.hypot(*b2.velocity))
            + abs(a2.angular_velocity) * float(np.hypot(*ca))
            + abs(b2.angular_velocity) * float(np.hypot(*cb)) + float(np.hypot(*g)))
    assert float(g1 @ n) >= -ROUND * gmag, \
        f"bodies still approach after the collision: n . g' = {float(g1 @ n):.3e}; {where}"
    ta, tb = _cross(ca, P), _cross(cb, P)
    ima, imb = 1.0 / shape_a.mass, 1.0 / shape_b.mass
    iia = 1.0 / shape_a.moment_of_inertia if type(shape_a).rotating else 0.0
    iib = 1.0 / shape_b.moment_of_inertia if type(shape_b).rotating else 0.0
    de = float(P @ g) + 0.5 * (pmag ** 2 * (ima + imb) + ta * ta * iia + tb * tb * iib)
    assert abs((e1 - e0) - de) <= tol_e + ROUND * abs(de), \
        f"energy change {e1 - e0:.6e} differs from the recorded formula {de:.6e}; {where}"
    # the declared law. P x n is a difference of two products of size |P| (rounding a
    # few EPS |P|); n . g' sums terms bounded by gmag, each rounded a few times, so
    # 4 ROUND gmag bounds its error while a 1 % error in e moves it by 0.01 e |n . g|
    # (|n . g| > 1e-6 of the speeds in random_touching_collision)
    if getattr(rule, "smooth", False):
        assert abs(_cross(P, n)) <= ROUND * pmag, \
            f"smooth rule with an impulse off the normal: P x n = {_cross(P, n):.3e}; {where}"
    gn = float(g @ n)
    e_law = rule.normal_restitution(gn, since_a, since_b) \
        if hasattr(rule, "normal_restitution") else None
    if e_law is not None:
        g1n = float(g1 @ n)
        assert abs(g1n + e_law * gn) <= 4.0 * ROUND * gmag, \
            (f"n . g' = {g1n:.12e} after n . g = {gn:.12e}: restitution {-g1n / gn:.12g}, "
             f"the rule declares e = {e_law!r} (since_a {since_a}, since_b {since_b}); "
             f"{where}")
    info["e"] = e_law
    info["dE"] = e1 - e0
    info["tol_e"] = tol_e
    info["gmag"] = gmag
    return a2, b2, info


def random_touching_collision(shape_a, shape_b, rng, speed=1.0, spin=3.0, extent=5.0):
    """Random touching, approaching bodies (a, b) of the two shapes (numpy ``rng``)."""
    while True:
        b = Body(rng.uniform(-extent, extent, 2), rng.normal(0.0, speed, 2),
                 rng.uniform(-math.pi, math.pi), rng.normal(0.0, spin))
        normal = _rot(rng.uniform(-math.pi, math.pi), np.array([1.0, 0.0]))
        pair = tuple(int(x) for x in rng.integers(0, 1 << 16, 2))
        a = touching_pair(shape_a, shape_b, b, rng.uniform(-math.pi, math.pi), normal,
                          pair, rng.normal(0.0, speed, 2), rng.normal(0.0, spin))
        n, ca, cb = contact_geometry(shape_a, a, shape_b, b)
        gn = float(contact_velocity(a, b, ca, cb) @ n)
        if gn > 0.0:  # reversing every velocity reverses g
            a = Body(a.position, -a.velocity, a.angle, -a.angular_velocity)
            b = Body(b.position, -b.velocity, b.angle, -b.angular_velocity)
        if abs(gn) > 1e-6 * speed:
            return a, b


def _random_since(rng):
    """Time since a previous collision: none (inf) half the time, else log-uniform in
    [1e-9, 1e3] (covers both sides of any history threshold such as a contact time)."""
    return math.inf if rng.random() < 0.5 else 10.0 ** rng.uniform(-9.0, 3.0)


def check_rule_conservation(rule, shape, other_shape=None, examples=200, seed=0):
    """Assert ``check_collision`` (conservation, and the rule's declared law) for
    ``examples`` random contacts of two bodies of ``shape`` (or ``shape`` against
    ``other_shape``), each with random times since the bodies' previous collisions.

    Parameters
    ----------
    rule : CollisionRule
    shape : Shape
    other_shape : Shape, optional
        Shape of the second body (default ``shape``).
    examples : int
        Number of random contacts. Default 200.
    seed : int
        Of the random contacts. Default 0.

    Raises
    ------
    AssertionError
        With the first violation."""
    rng = np.random.default_rng(seed)
    other = shape if other_shape is None else other_shape
    for _ in range(examples):
        a, b = random_touching_collision(shape, other, rng)
        check_collision(rule, shape, a, other, b, origin=rng.uniform(-5.0, 5.0, 2),
                        since_a=_random_since(rng), since_b=_random_since(rng))


# ---------------------------------------------------------------------------------
# the restitution law on a collision log


def logged_collision_masses(shape, log):
    """(J, K) of every collision of ``log`` (a ``CollisionLog`` of a scene of ``shape``).

    J = |P| is the logged impulse's magnitude and n = P / J its direction (the normal,
    for a smooth rule); the arms are ca = ``log.contact`` and cb = ca +
    ``log.separation`` (the same point relative to j's centre), and K = 2/m +
    ((ca x n)^2 + (cb x n)^2)/I the inverse effective mass along n, with the arm terms
    only for shapes that rotate (the engine applies no torque to disks).
    """
    p = np.asarray(log.impulse, dtype=float)
    j = np.hypot(p[:, 0], p[:, 1])
    n = p / np.where(j > 0.0, j, 1.0)[:, None]
    k = np.full(len(j), 2.0 / shape.mass)
    if type(shape).rotating:
        ca = np.asarray(log.contact, dtype=float)
        cb = ca + np.asarray(log.separation, dtype=float)
        arm_a = ca[:, 0] * n[:, 1] - ca[:, 1] * n[:, 0]
        arm_b = cb[:, 0] * n[:, 1] - cb[:, 1] * n[:, 0]
        k += (arm_a * arm_a + arm_b * arm_b) / shape.moment_of_inertia
    return j, k


def restitution_energy_lost(shape, log, e):
    """The kinetic energy each logged collision must have lost if it was a smooth
    collision with restitution ``e`` (a number, or one per collision):
    (1 - e) / (1 + e) J^2 K / 2 (J, K: ``logged_collision_masses``).

    From the law n . g' = -e n . g with P = J n: J = (1 + e) |n . g| / K, and the
    energy lost (1 - e^2) (n . g)^2 / (2 K) written with J instead of n . g.

    Parameters
    ----------
    shape : Shape
        The scene's shape.
    log : CollisionLog
    e : float or array_like
        One restitution, or one per collision.

    Returns
    -------
    numpy.ndarray
        The energy each collision must have lost.
    """
    j, k = logged_collision_masses(shape, log)
    e = np.asarray(e, dtype=float)
    return (1.0 - e) / (1.0 + e) * 0.5 * j * j * k


def check_logged_restitution(shape, log, e, speed):
    """Assert that every collision of ``log`` lost the energy that restitution ``e``
    (a number, or one per collision) predicts from the impulse it exchanged
    (``restitution_energy_lost``); returns those predicted losses.

    This ties the engine's record of each collision (impulse, arms, energy lost) to
    the restitution law: a kernel whose impulse follows another e, or an energy record
    that does not match the impulse, fails it. Elastic rules record no loss (the
    engine compiles the bookkeeping out), so there it says nothing: compare the
    kinetic energy of the states instead. ``speed`` must bound the contact velocities
    |g| of the collisions: the recorded loss -(P . g + J^2 K / 2) carries roundings of
    a few EPS (J |g| + J^2 K), so the tolerance per collision is
    ROUND (J speed + J^2 K), far below the change a 1 % error in e makes.

    Parameters
    ----------
    shape : Shape
    log : CollisionLog
        Of a smooth rule.
    e : float or array_like
        One restitution, or one per collision (``since_previous`` helps with
        history-dependent laws).
    speed : float
        Bound on the contact velocities |g|.

    Returns
    -------
    numpy.ndarray
        The predicted losses.

    Raises
    ------
    AssertionError
        Naming the first collision whose loss does not match.
    """
    j, k = logged_collision_masses(shape, log)
    law = restitution_energy_lost(shape, log, e)
    lost = np.asarray(log.energy_lost, dtype=float)
    tol = ROUND * (j * float(speed) + j * j * k)
    bad = np.flatnonzero(~(np.abs(lost - law) <= tol))
    if len(bad):
        q = int(bad[0])
        ratio = 2.0 * lost[q] / (j[q] * j[q] * k[q])  # (1 - e) / (1 + e) as recorded
        e_q = np.broadcast_to(np.asarray(e, dtype=float), lost.shape)[q]
        raise AssertionError(
            f"{len(bad)} of {len(lost)} logged collisions break restitution e: the first, "
            f"bodies {int(log.i[q])} and {int(log.j[q])} at t = {float(log.time[q])!r}, "
            f"lost {lost[q]:.12e} where e = {float(e_q)!r} and its impulse {j[q]:.6e} "
            f"give {law[q]:.12e} (tolerance {tol[q]:.3e}); its record means e = "
            f"{(1.0 - ratio) / (1.0 + ratio):.12g}")
    return law


def since_previous(log, n, last=None):
    """For every collision of ``log`` the time since body i's (j's) previous collision,
    in the log or before it, as the engine hands them to a rule's kernel.

    Parameters
    ----------
    log : CollisionLog
    n : int
        Number of bodies.
    last : array_like, optional
        Each body's last collision time before the log (default: none, inf).

    Returns
    -------
    since_i, since_j : numpy.ndarray"""
    prev = np.full(n, -math.inf) if last is None else np.array(last, dtype=float)
    si = np.empty(len(log))
    sj = np.empty(len(log))
    for q in range(len(log)):
        t, a, b = float(log.time[q]), int(log.i[q]), int(log.j[q])
        si[q] = t - prev[a]
        sj[q] = t - prev[b]
        prev[a] = prev[b] = t
    return si, sj


# ---------------------------------------------------------------------------------
# time to contact


@nb.njit
def _sample_gaps(gap_fn, pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, ts):
    out = np.empty(len(ts))
    for k in range(len(ts)):
        t = ts[k]
        out[k] = gap_fn(pa, pb, rx + vx * t, ry + vy * t, tha + wa * t, thb + wb * t)
    return out


def gaps_along(shape_a, body_a, shape_b, body_b, times):
    """gap(body_a.moved(t), body_b.moved(t)) for every t of ``times`` (compiled loop).

    Non-rotating shapes (disks) do not turn, as in ``time_to_contact``.
    """
    r = body_a.position - body_b.position
    v = body_a.velocity - body_b.velocity
    wa = body_a.angular_velocity if type(shape_a).rotating else 0.0
    wb = body_b.angular_velocity if type(shape_b).rotating else 0.0
    return _sample_gaps(gap_kernel(shape_a, shape_b), shape_a.params(), shape_b.params(),
                        r[0], r[1], v[0], v[1], body_a.angle, wa, body_b.angle, wb,
                        np.asarray(times, dtype=float))


def brute_force_time_to_contact(shape_a, body_a, shape_b, body_b, t_max, samples=20001,
                                depth=1e-11, level=0.0):
    """Independent reference for ``time_to_contact``: (t_first, min_gap).

    The gap is sampled at ``samples`` equally spaced times on [0, t_max]; the first
    sample with gap < -depth (a real overlap, deeper than the engine's contact
    tolerance of ~5e-13 sigma) brackets the first crossing with the sample before it,
    refined by bisection on gap < ``level`` to one ulp of time. Returns inf if no sample
    overlaps (an overlap shorter than t_max / samples can be missed). Bodies already
    overlapping at t = 0 give t_first = 0.

    Parameters
    ----------
    shape_a, body_a, shape_b, body_b
        The two bodies and how they move.
    t_max : float
        End of the search.
    samples : int
        Equally spaced gap samples on [0, t_max]. Default 20001.
    depth : float
        Overlap that counts as a crossing. Default 1e-11.
    level : float
        Gap whose crossing the bisection refines, in [-depth, 0]: 0 (the default) the
        zero of the gap, -depth the time the overlap first reaches ``depth`` (a bound
        no contact search may pass, grazing or not).

    Returns
    -------
    t_first : float
        First contact time, or inf.
    min_gap : float
        Smallest sampled gap.
    """
    ts = np.linspace(0.0, t_max, samples)
    gs = gaps_along(shape_a, body_a, shape_b, body_b, ts)
    below = np.flatnonzero(gs < -depth)
    gmin = float(gs.min())
    if len(below) == 0:
        return math.inf, gmin
    k = int(below[0])
    if k == 0:
        return 0.0, gmin
    lo, hi = float(ts[k - 1]), float(ts[k])  # gap(lo) >= -depth, gap(hi) < -depth
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if gaps_along(shape_a, body_a, shape_b, body_b, [mid])[0] < level:
            hi = mid
        else:
            lo = mid
    return hi, gmin


def check_shape_contact(shape, examples=100, seed=0, other_shape=None):
    """Assert the Shape kernel contract on random touching pairs of ``shape``.

    At a constructed contact: gap within rounding of 0; unit normal; the two contact
    arms name one point (cb = ca + r_a - r_b) within both bounding radii; moving a
    by -h n (h = 1e-6 x range) makes the bodies overlap, by +h n separates them by at
    most h (gap is a distance); gap is symmetric and invariant under translating and
    rotating the frame; and bodies rewound by tau from the contact with approaching
    velocities are predicted to touch no later than tau, at a true zero of the gap,
    with no overlap before it (dense sampling).

    Parameters
    ----------
    shape : Shape
    examples : int
        Number of random contacts. Default 100.
    seed : int
        Of the random contacts. Default 0.
    other_shape : Shape, optional
        Shape of the second body (default ``shape``).

    Raises
    ------
    AssertionError
        With the first violation.
    """
    rng = np.random.default_rng(seed)
    other = shape if other_shape is None else other_shape
    reach = shape.bounding_radius + other.bounding_radius
    tol_g = 1e-12 * reach + ROUND * 10.0  # positions up to |r| ~ 10: 64 eps x 10
    for _ in range(examples):
        a, b = random_touching_collision(shape, other, rng)
        where = f"shapes {shape!r} / {other!r}, bodies {a!r}, {b!r}"
        g0 = gap(shape, a, other, b)
        assert abs(g0) <= tol_g, f"gap {g0:.3e} at a constructed contact; {where}"
        n, ca, cb = contact_geometry(shape, a, other, b)
        assert abs(math.hypot(*n) - 1.0) <= ROUND, f"normal {n.tolist()} is not a unit vector; {where}"
        r = a.position - b.position
        assert np.all(np.abs(cb - (ca + r)) <= ROUND * (np.abs(ca) + np.abs(r))), \
            f"contact arms ca {ca.tolist()}, cb {cb.tolist()} are not one point; {where}"
        assert math.hypot(*ca) <= shape.bounding_radius * (1 + 1e-9) + tol_g, \
            f"contact point outside a's bounding circle; {where}"
        assert math.hypot(*cb) <= other.bounding_radius * (1 + 1e-9) + tol_g, \
            f"contact point outside b's bounding circle; {where}"
        h = 1e-6 * reach
        g_in = gap(shape, Body(a.position - h * n, a.velocity, a.angle), other, b)
        g_out = gap(shape, Body(a.position + h * n, a.velocity, a.angle), other, b)
        assert g_in < -0.5 * h, f"moving a into b along -n gives gap {g_in:.3e}, not < 0; {where}"
        assert g_out <= h * (1 + 1e-6) + tol_g, \
            f"moving a by h along n grows the gap by {g_out:.3e} > h = {h:.3e}; {where}"
        g_sw = gap(other, b, shape, a)
        assert abs(g_sw - g0) <= tol_g, f"gap not symmetric: {g0:.3e} vs {g_sw:.3e}; {where}"
        phi = rng.uniform(-math.pi, math.pi)
        shift = rng.uniform(-10.0, 10.0, 2)
        ar = Body(_rot(phi, a.position) + shift, a.velocity, a.angle + phi)
        br = Body(_rot(phi, b.position) + shift, b.velocity, b.angle + phi)
        g_rot = gap(shape, ar, other, br)
        assert abs(g_rot - g0) <= 4 * tol_g, \
            f"gap not invariant under a rigid motion of the frame: {g0:.3e} vs {g_rot:.3e}; {where}"
        # rewind from the contact and predict it
        tau = rng.uniform(0.05, 1.0)
        a0, b0 = a.moved(-tau), b.moved(-tau)
        if brute_force_time_to_contact(shape, a0, other, b0, tau, samples=2001)[0] < tau:
            continue  # the rewound path crosses another contact first: nothing to check
        t = time_to_contact(shape, a0, other, b0, 2.0 * tau)
        # the rewound contact is at tau up to the rounding of the rewound positions
        # (ROUND x coordinates) divided by the approach speed |n . g|
        gn = abs(float(contact_velocity(a, b, ca, cb) @ n))
        scale = float(np.abs(a0.position).max() + np.abs(b0.position).max())
        t_tol = 1e-12 * tau + (tol_g + ROUND * scale) / gn
        assert t <= tau + t_tol, f"contact at tau = {tau} predicted at {t}; {where}"
        gt = gap(shape, a0.moved(t), other, b0.moved(t))
        assert abs(gt) <= 1e-10 * reach, f"predicted contact at {t} has gap {gt:.3e}; {where}"
