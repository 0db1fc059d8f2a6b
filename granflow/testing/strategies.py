"""Hypothesis strategies for granflow's shapes, bodies and contacts (needs hypothesis).

    from granflow.testing import strategies as gst
    @given(gst.touching_collisions())
    def test_my_rule(c): check_collision(MyRule(), *c)

Shapes: ``disks``, ``dumbbells`` (aspect L/D in [0, 1]), ``fused_disks`` (k disks at
arbitrary offsets, explicit mass and moment of inertia) and ``shapes`` (any of them).
Bodies: ``bodies`` (from ``vectors`` for positions and velocities, ``angles`` for
orientations, ``spins``); boxes and states: ``boxes``, ``box_states`` (bodies inside a
periodic box, with a shear offset), ``image_rows``; for rules, ``since_times`` (time
since a body's previous collision). Contacts (each drawn with its shapes unless they
are given):
``touching_collisions`` (touching, approaching at the contact), ``free_pairs`` (apart
at t = 0, moving and spinning at random), ``near_grazing_pairs`` (rewound from a
contact whose normal approach speed is a tiny fraction of the contact velocity) and
``receding_pairs`` (bounding circles apart and separating: they never touch).
"""

import math

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from ..contact import Body, contact_geometry, gap
from ..shapes import Disk, FusedDisks
from ..state import State
from .contract import contact_velocity, gaps_along, touching_pair


def reals(lo, hi):
    """Finite floats in [lo, hi]."""
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def angles():
    """Angles in [-pi, pi] (radians)."""
    return reals(-math.pi, math.pi)


def disks(min_diameter=0.2, max_diameter=3.0):
    """Disks of diameter in [min_diameter, max_diameter] and mass in [0.2, 5]."""
    return st.builds(Disk, diameter=reals(min_diameter, max_diameter),
                     mass=reals(0.2, 5.0))


def _not_tiny(x, floor=1e-9):
    """x, or 0 if 0 < |x| < floor (keeps products of spins and arms from underflowing;
    the underflow itself is covered by a dedicated test)."""
    return 0.0 if abs(x) < floor else x


def spins(bound):
    """Angular velocities in [-bound, bound], 0 or at least 1e-9 in magnitude."""
    return reals(-bound, bound).map(_not_tiny)


def _not_nearly_one(x):
    """Aspects within 1e-12 of 1 (but not 1) crash FusedDisks' area computation
    (acos of 1 + ulp); that bug has its own test, so keep it out of other tests."""
    return 1.0 if abs(x - 1.0) < 1e-12 else x


def dumbbells(min_aspect=0.0, max_aspect=1.0):
    """The paper's dumbbells: aspect L/D in [min_aspect, max_aspect] (0 or >= 1e-9),
    D in [0.3, 2]."""
    return st.builds(FusedDisks.dumbbell,
                     aspect=reals(min_aspect, max_aspect).map(_not_tiny).map(_not_nearly_one),
                     diameter=reals(0.3, 2.0), mass=reals(0.2, 5.0))


@st.composite
def fused_disks(draw, k=st.integers(1, 4)):
    """General rigid unions of k disks (offsets in [-1, 1]^2, diameters in [0.2, 1.5])
    with an explicit mass and moment of inertia (so the centre of mass need not be the
    centroid)."""
    count = draw(k) if not isinstance(k, int) else k
    offsets = [[draw(reals(-1.0, 1.0)), draw(reals(-1.0, 1.0))] for _ in range(count)]
    diameters = [draw(reals(0.2, 1.5)) for _ in range(count)]
    mass = draw(reals(0.2, 5.0))
    inertia = mass * draw(reals(0.01, 2.0))
    return FusedDisks(offsets=offsets, diameters=diameters, mass=mass,
                      moment_of_inertia=inertia)


def shapes():
    """Any built-in shape: disks, dumbbells or general disk unions."""
    return st.one_of(disks(), dumbbells(), fused_disks())


def vectors(bound):
    """2-vectors with components in [-bound, bound]."""
    return st.tuples(reals(-bound, bound), reals(-bound, bound)).map(np.array)


def bodies(extent=5.0, speed=2.0, spin=5.0):
    """Bodies at positions in [-extent, extent]^2, velocities in [-speed, speed]^2,
    any angle and angular velocity in [-spin, spin]."""
    return st.builds(Body, vectors(extent), vectors(speed), angles(), spins(spin))


def _unit(theta):
    return np.array([math.cos(theta), math.sin(theta)])


@st.composite
def touching_collisions(draw, shape_a=None, shape_b=None, speed=2.0, spin=5.0):
    """(shape_a, body_a, shape_b, body_b): touching (gap 0 by construction, see
    ``contract.touching_pair``) and approaching at the contact (n . g < 0, with
    |n . g| at least 1e-6 of the velocity scale)."""
    sa = draw(shapes()) if shape_a is None else shape_a
    sb = draw(shapes()) if shape_b is None else shape_b
    b = draw(bodies(speed=speed, spin=spin))
    a = touching_pair(sa, sb, b, draw(angles()), _unit(draw(angles())),
                      (draw(st.integers(0, 7)), draw(st.integers(0, 7))),
                      draw(vectors(speed)), draw(spins(spin)))
    n, ca, cb = contact_geometry(sa, a, sb, b)
    gn = float(contact_velocity(a, b, ca, cb) @ n)
    assume(abs(gn) > 1e-6 * speed)
    if gn > 0.0:  # reversing every velocity reverses g
        a = Body(a.position, -a.velocity, a.angle, -a.angular_velocity)
        b = Body(b.position, -b.velocity, b.angle, -b.angular_velocity)
    return sa, a, sb, b


@st.composite
def free_pairs(draw, shape_a=None, shape_b=None, speed=2.0, spin=8.0):
    """(shape_a, body_a, shape_b, body_b) apart at t = 0 (gap > 1e-6), centres within
    3 lengths of contact range, random velocities and spins (they may or may not meet)."""
    sa = draw(dumbbells()) if shape_a is None else shape_a
    sb = sa if shape_b is None else shape_b
    reach = sa.bounding_radius + sb.bounding_radius
    b = Body(draw(vectors(3.0)), draw(vectors(speed)), draw(angles()), draw(spins(spin)))
    dist = draw(reals(0.3 * reach, reach + 3.0))
    a = Body(b.position + dist * _unit(draw(angles())), draw(vectors(speed)), draw(angles()),
             draw(spins(spin)))
    assume(gap(sa, a, sb, b) > 1e-6)
    return sa, a, sb, b


@st.composite
def near_grazing_pairs(draw, shape_a=None, shape_b=None, speed=2.0, spin=8.0):
    """(shape_a, body_a, shape_b, body_b, tau, eps): bodies that touch at time tau (by
    construction) with normal approach speed n . g = -eps |g| at the contact, eps in
    [1e-6, 1e-2]; rewound to time 0."""
    sa = draw(dumbbells()) if shape_a is None else shape_a
    sb = sa if shape_b is None else shape_b
    b = draw(bodies(extent=3.0, speed=speed, spin=spin))
    a = touching_pair(sa, sb, b, draw(angles()), _unit(draw(angles())),
                      (draw(st.integers(0, 1)), draw(st.integers(0, 1))),
                      draw(vectors(speed)), draw(spins(spin)))
    n, ca, cb = contact_geometry(sa, a, sb, b)
    g = contact_velocity(a, b, ca, cb)
    gt = g - float(g @ n) * n
    assume(math.hypot(*gt) > 0.05 * speed)
    eps = 10.0 ** draw(reals(-6.0, -2.0))
    # change a's velocity so that n . g = -eps |g_t| (tangential part unchanged)
    va = a.velocity - float(g @ n) * n - eps * math.hypot(*gt) * n
    a = Body(a.position, va, a.angle, a.angular_velocity)
    tau = draw(reals(0.05, 2.0))
    a0, b0 = a.moved(-tau), b.moved(-tau)
    # the rewound path must not pass through b before tau (sampled)
    assume(gaps_along(sa, a0, sb, b0, np.linspace(0.0, tau * (1.0 - 1e-3), 1001)).min() > 0.0)
    return sa, a0, sb, b0, tau, eps


@st.composite
def receding_pairs(draw, shape_a=None, shape_b=None, speed=2.0, spin=8.0):
    """(shape_a, body_a, shape_b, body_b): bounding circles apart by at least 1e-3
    and centres separating (r . v >= 0), so the bodies never touch."""
    sa = draw(dumbbells()) if shape_a is None else shape_a
    sb = sa if shape_b is None else shape_b
    reach = sa.bounding_radius + sb.bounding_radius
    u = _unit(draw(angles()))
    dist = reach + draw(reals(1e-3, 2.0))
    b = draw(bodies(extent=3.0, speed=speed, spin=spin))
    # relative velocity with r . v >= 0: outward part >= 0 plus any tangential part
    v = draw(reals(0.0, speed)) * u + draw(reals(-speed, speed)) * np.array([-u[1], u[0]])
    a = Body(b.position + dist * u, b.velocity + v, draw(angles()), draw(spins(spin)))
    return sa, a, sb, b


def since_times():
    """Time since a body's previous collision, as a rule's kernel receives it: inf (none)
    or log-uniform in [1e-9, 1e3] (both sides of any history threshold, such as the TC
    model's contact time)."""
    return st.one_of(st.just(math.inf), reals(-9.0, 3.0).map(lambda x: 10.0 ** x))


def boxes(min_side=6.0, max_side=30.0):
    """Box sides (lx, ly) in [min_side, max_side] (D)."""
    return st.tuples(reals(min_side, max_side), reals(min_side, max_side)).map(np.array)


def image_rows(bound=3):
    """Image rows ky in [-bound, bound] (integers)."""
    return st.integers(-bound, bound)


@st.composite
def box_states(draw, n=2, box=None, speed=2.0, spin=5.0):
    """``State`` of ``n`` bodies at positions inside [0, lx) x [0, ly) (``box``, or
    drawn by ``boxes``), velocities in [-speed, speed]^2, any angle, spins in
    [-spin, spin], and a shear offset in [0, lx). Bodies may overlap: this is a state
    for the boundary's bookkeeping, not for a run."""
    lx, ly = draw(boxes()) if box is None else box
    frac = st.floats(0.0, 1.0, exclude_max=True)
    # (frac * side rounds to side for frac within an ulp of 1: % puts it at 0)
    positions = [[draw(frac) * lx % lx, draw(frac) * ly % ly] for _ in range(n)]
    return State(positions, [draw(vectors(speed)) for _ in range(n)],
                 [draw(angles()) for _ in range(n)], [draw(spins(spin)) for _ in range(n)],
                 [lx, ly], shear_offset=draw(frac) * lx)
