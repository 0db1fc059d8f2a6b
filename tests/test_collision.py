"""One collision: contact geometry and the NormalRestitution impulse (requirement 1).

Touching configurations are built exactly (granflow.testing.contract.touching_pair):
disk p of a is put against disk q of b along a drawn normal and a is then pushed out
along it until no other disk pair overlaps, so the gap is 0 up to rounding. The
impulse is the rule's compiled kernel, applied as the engine applies it.

Tolerances: every checked quantity is a short sum of products of numbers of size
|v|, |r|, |P|, I |w| that were each rounded a few times, so its rounding error is
below a few EPS x the sum of those magnitudes; contract.ROUND = 64 EPS gives a wide
margin while a wrong factor, sign or lever arm is an error of order one.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import granflow as gf
from granflow.contact import contact_geometry, gap
from granflow.testing import check_collision, check_rule_conservation, check_shape_contact
from granflow.testing import strategies as gst
from granflow.testing.contract import ROUND, contact_velocity

restitution = st.one_of(st.just(1.0), st.floats(0.0, 1.0, exclude_min=True))
SETTINGS = settings(max_examples=300, deadline=None)


def _rot(theta, v):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _surface_distance(shape, body, point):
    """Signed distance of a world point from the union of the body's disks (numpy)."""
    offsets, diameters = shape.disks()
    centres = body.position + np.array([_rot(body.angle, o) for o in offsets])
    return float(np.min(np.hypot(*(point - centres).T) - 0.5 * diameters))


@SETTINGS
@given(c=gst.touching_collisions(), e=restitution, origin=gst.vectors(10.0))
def test_one_collision_conserves_and_restitutes(c, e, origin):
    sa, a, sb, b = c
    rule = gf.NormalRestitution(e)
    # momentum, angular momentum about `origin` (r x p + I w), no energy created,
    # separating afterwards, energy change = the formula the engine records
    a2, b2, info = check_collision(rule, sa, a, sb, b, origin=origin)
    n, g, P, k = info["n"], info["g"], info["impulse"], info["K"]
    gn = float(g @ n)
    # smooth bodies: the impulse is along the normal, J = -(1 + e) g.n / K
    assert abs(P[0] * n[1] - P[1] * n[0]) <= ROUND * math.hypot(*P)
    # (g.n carries the rounding of g's tangential part too: relative to |g|, not g.n)
    assert abs(float(P @ n) + (1.0 + e) * gn / k) <= ROUND * (1.0 + e) * info["gmag"] / k
    # restitution: n . g' = -e n . g (rounding of g' bounded by ROUND x its terms)
    g1 = contact_velocity(a2, b2, info["ca"], info["cb"])
    assert abs(float(g1 @ n) + e * gn) <= ROUND * info["gmag"] * 4
    # energy: conserved for e = 1, else lost exactly (1 - e^2) (g.n)^2 / (2 K)
    loss = (1.0 - e * e) * gn * gn / (2.0 * k)
    assert abs(-info["dE"] - loss) <= info["tol_e"] + ROUND * loss
    if e == 1.0:
        assert abs(info["dE"]) <= info["tol_e"]


@SETTINGS
@given(c=gst.touching_collisions())
def test_contact_geometry_of_disk_unions(c):
    sa, a, sb, b = c
    scale = 10.0 + sa.bounding_radius + sb.bounding_radius  # |positions| <= ~10
    # gap 0 by construction: the rounding of |d| - sigma for |d| ~ scale
    assert abs(gap(sa, a, sb, b)) <= ROUND * scale
    n, ca, cb = contact_geometry(sa, a, sb, b)
    assert math.hypot(*n) == pytest.approx(1.0, abs=ROUND)
    # one contact point, on the surface of both bodies, normal from b into a
    pa, pb = a.position + ca, b.position + cb
    assert np.allclose(pa, pb, rtol=0.0, atol=ROUND * scale)
    # where two disk pairs touch at once the contact kernel may pick any pair whose gap
    # is within CONTACT_BAND = 1e-9 sigma of the smallest (shapes/fused_disks.py); the
    # point then sits at most that gap off a surface (sigma <= 3 here)
    on_surface = ROUND * scale + 1e-9 * 3.0
    assert abs(_surface_distance(sa, a, pa)) <= on_surface
    assert abs(_surface_distance(sb, b, pb)) <= on_surface
    h = 1e-6
    assert _surface_distance(sb, b, pb + h * n) > 0.5 * h   # outward from b
    assert _surface_distance(sa, a, pa - h * n) > 0.5 * h   # outward from a


@settings(max_examples=200, deadline=None)
@given(sa=gst.shapes(), sb=gst.shapes(), a=gst.bodies(), b=gst.bodies())
def test_gap_matches_independent_disk_union_distance(sa, sb, a, b):
    """The gap kernel is the smallest |d_pq| - sigma_pq over disk pairs (numpy)."""
    oa, da = sa.disks()
    ob, db = sb.disks()
    ca = a.position + np.array([_rot(a.angle, o) for o in oa])
    cb = b.position + np.array([_rot(b.angle, o) for o in ob])
    d = np.hypot(*(ca[:, None, :] - cb[None, :, :]).transpose(2, 0, 1))
    expect = float(np.min(d - 0.5 * (da[:, None] + db[None, :])))
    assert gap(sa, a, sb, b) == pytest.approx(expect, abs=ROUND * 20.0)


def test_contract_checks_pass_for_builtins():
    three = gf.FusedDisks([[0.0, 0.0], [0.8, 0.3], [-0.5, 0.6]], [1.0, 0.6, 0.9],
                          moment_of_inertia=0.4)
    tc = gf.TCModel(gf.NormalRestitution(0.5), contact_time=1e-4)
    for shape in (gf.Disk(), gf.FusedDisks.dumbbell(0.0), gf.FusedDisks.dumbbell(1.0), three):
        check_shape_contact(shape, examples=40)
        for rule in (gf.NormalRestitution(1.0), gf.NormalRestitution(0.3), tc):
            check_rule_conservation(rule, shape, examples=60)
    check_rule_conservation(gf.NormalRestitution(0.7), gf.Disk(2.0),
                            gf.FusedDisks.dumbbell(1.0), examples=60)


def test_builtin_rules_declare_their_law():
    rule = gf.NormalRestitution(0.7)
    assert rule.smooth and rule.normal_restitution(-1.0, math.inf, math.inf) == 0.7
    tc = gf.TCModel(rule, contact_time=1e-3)
    assert tc.smooth
    assert tc.normal_restitution(-1.0, 1e-4, math.inf) == 1.0
    assert tc.normal_restitution(-1.0, math.inf, 1e-4) == 1.0
    assert tc.normal_restitution(-1.0, 1e-3, 2e-3) == 0.7
    # a rule that declares nothing gets the conservation checks only
    assert _ArmlessRule().normal_restitution(-1.0, 0.0, 0.0) is None
    assert not _ArmlessRule.smooth


# A deliberately wrong rule: the lever arms are left out of K, so J is too large for
# off-centre contacts and an elastic collision creates energy. The contract must catch it.
import numba as nb  # noqa: E402


@nb.njit
def _armless_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx, gy,
                     since_a, since_b):
    j = -(1.0 + rp[0]) * (gx * nx + gy * ny) / (inv_ma + inv_mb)
    return j * nx, j * ny


class _ArmlessRule(gf.CollisionRule):
    dissipative = False

    def params(self):
        return np.array([1.0])

    def kernels(self):
        return gf.rules.RuleKernels(_armless_impulse)

    def to_dict(self):
        return {"type": "Armless"}


def test_contract_catches_a_wrong_rule():
    with pytest.raises(AssertionError, match="energy|approach"):
        check_rule_conservation(_ArmlessRule(), gf.FusedDisks.dumbbell(1.0), examples=50)


def test_dumbbell_with_touching_disks_up_to_rounding():
    """aspect one ulp below 1: the two disks touch up to rounding. The area integral's
    acos argument (r^2 + d^2 - r^2) / (2 r d) rounds above 1 -> ValueError (found by
    hypothesis); the body is valid and must be built."""
    shape = gf.FusedDisks.dumbbell(0.9999999999999999, diameter=1.6738324780830658)
    d = 1.6738324780830658
    assert shape.area == pytest.approx(2.0 * math.pi * d * d / 4.0, rel=1e-12)


@pytest.mark.parametrize("aspect", [1e-300, 1e-17, 1e-14, 1e-9])
def test_dumbbell_with_disks_a_rounding_apart_has_the_area_of_one(aspect):
    """Disks whose centres are a few ulps apart were both counted (the test whether an
    arc lies inside the other disk cannot tell the two circles apart): twice a disk's
    area at aspect 1e-17. The union of two disks L apart has area pi D^2 / 4 + D L to
    first order in L."""
    d = 1.3
    shape = gf.FusedDisks.dumbbell(aspect, diameter=d)
    assert shape.area == pytest.approx(math.pi * d * d / 4.0 + d * d * aspect, rel=1e-11)
    assert shape.moment_of_inertia == pytest.approx(d * d / 8.0, rel=1e-8)


# Rules whose kernels break the law they declare: the contract kit must catch each,
# and it must say nothing of the law of a rule that declares none.


@nb.njit
def _low_e_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx, gy,
                   since_a, since_b):
    """(1 + 0.99 e) instead of (1 + e): a 1 % too small restitution."""
    gn = gx * nx + gy * ny
    arm_a = cax * ny - cay * nx
    arm_b = cbx * ny - cby * nx
    k = inv_ma + inv_mb + arm_a * arm_a * inv_ia + arm_b * arm_b * inv_ib
    j = -(1.0 + 0.99 * rp[0]) * gn / k
    return j * nx, j * ny


@nb.njit
def _tilted_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx, gy,
                    since_a, since_b):
    """The right normal component plus a small tangential one (friction-like)."""
    gn = gx * nx + gy * ny
    arm_a = cax * ny - cay * nx
    arm_b = cbx * ny - cby * nx
    k = inv_ma + inv_mb + arm_a * arm_a * inv_ia + arm_b * arm_b * inv_ib
    j = -(1.0 + rp[0]) * gn / k
    return j * nx - 1e-3 * j * ny, j * ny + 1e-3 * j * nx


@nb.njit
def _history_blind_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby,
                           gx, gy, since_a, since_b):
    """A TC model that forgets its contact time: always e = rp[0]."""
    gn = gx * nx + gy * ny
    arm_a = cax * ny - cay * nx
    arm_b = cbx * ny - cby * nx
    k = inv_ma + inv_mb + arm_a * arm_a * inv_ia + arm_b * arm_b * inv_ib
    j = -(1.0 + rp[0]) * gn / k
    return j * nx, j * ny


class _KernelRule(gf.CollisionRule):
    """A rule with a given kernel, declaring normal restitution ``e`` (or, with
    ``contact_time``, the TC model's law) unless ``declares`` is False."""

    dissipative = True

    def __init__(self, kernel, e, declares=True, smooth=True, contact_time=None):
        self.kernel, self.e, self.declares = kernel, e, declares
        self.smooth, self.contact_time = smooth, contact_time

    def params(self):
        return np.array([self.e, self.contact_time or 0.0])

    def kernels(self):
        return gf.rules.RuleKernels(self.kernel)

    def to_dict(self):
        return {"type": "KernelRule"}

    def normal_restitution(self, gn, since_a, since_b):
        if not self.declares:
            return None
        if self.contact_time is not None and min(since_a, since_b) < self.contact_time:
            return 1.0
        return self.e


@pytest.mark.parametrize("shape", [gf.Disk(), gf.FusedDisks.dumbbell(1.0)],
                         ids=["disk", "dumbbell"])
def test_contract_checks_the_declared_law_against_the_kernel(shape):
    # the 1 % restitution error conserves momentum and creates no energy: only the law
    # catches it (and without a declared law the kit has nothing to compare)
    with pytest.raises(AssertionError, match=r"restitution 0\.59.*declares e = 0\.6"):
        check_rule_conservation(_KernelRule(_low_e_impulse, 0.6), shape, examples=20)
    check_rule_conservation(_KernelRule(_low_e_impulse, 0.6, declares=False), shape,
                            examples=20)
    # a tangential impulse: on disks (which do not spin) it breaks angular momentum
    # already; on dumbbells it conserves everything, and the smoothness check says so
    with pytest.raises(AssertionError,
                       match="off the normal" if type(shape).rotating else "angular momentum"):
        check_rule_conservation(_KernelRule(_tilted_impulse, 0.6), shape, examples=20)
    # the kit draws times since the previous collisions on both sides of 1e-4
    with pytest.raises(AssertionError, match="declares e = 1.0"):
        check_rule_conservation(_KernelRule(_history_blind_impulse, 0.6, contact_time=1e-4),
                                shape, examples=40)
