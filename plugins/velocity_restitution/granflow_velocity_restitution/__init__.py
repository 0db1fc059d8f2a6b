"""``VelocityDependentRestitution(e_min, b)``: normal restitution that depends on the
impact speed, a granflow collision rule written as a plugin.

With v = -n . g > 0 the normal approach speed of the contact points (g the relative
velocity of the contact points, n the unit normal from b into a), the restitution is

    e(v) = max(e_min, 1 - b v^(3/4))

the form Bizon, Shattuck, Swift, McCormick and Swinney used for vibrated granular
layers (Phys. Rev. Lett. 80, 57 (1998)): slow impacts are nearly elastic, which keeps
the collision rate of a cooling cluster finite (no inelastic collapse), fast ones lose
as much as with e_min. The impulse is the normal one of ``granflow.NormalRestitution``
with e = e(v) (eq. 2.2 of Reddy, Talbot & Kumaran 2010), so n . g' = -e(v) n . g and
momentum and angular momentum are conserved exactly; the energy lost is
(1 - e(v)^2) v^2 / (2 K), K = 1/m_a + 1/m_b + (ca x n)^2/I_a + (cb x n)^2/I_b.

Units: b in (D / tau)^(-3/4), so that b v^(3/4) is dimensionless.
"""

import math

import attrs
import numba as nb
import numpy as np

import granflow
from granflow.rules import CollisionRule, RuleKernels
from granflow.rules.normal_restitution import normal_impulse


@nb.njit
def restitution(e_min, b, v):
    """e(v) = max(e_min, 1 - b v^(3/4)) for the approach speed v >= 0."""
    return max(e_min, 1.0 - b * v ** 0.75)


@nb.njit
def velocity_restitution_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay,
                                 cbx, cby, gx, gy, since_a, since_b):
    """Impulse on a: eq. (2.2) with e = e(-n . g), rp = [e_min, b]."""
    e = restitution(rp[0], rp[1], -(gx * nx + gy * ny))
    return normal_impulse(e, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby,
                          gx, gy)


def _e_min(value):
    value = float(value)
    if not (math.isfinite(value) and 0.0 < value <= 1.0):
        raise granflow.ParameterError(
            f"e_min must be in (0, 1], got {value!r}: the restitution of the fastest "
            "impacts (1 = elastic)")
    return value


def _b(value):
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise granflow.ParameterError(
            f"b must be finite and >= 0, got {value!r}: e(v) = max(e_min, 1 - b v^(3/4)), "
            "b = 0 is elastic")
    return value


@granflow.register
@attrs.frozen
class VelocityDependentRestitution(CollisionRule):
    """e(v) = max(e_min, 1 - b v^(3/4)) for the normal approach speed v (module
    docstring)."""

    e_min: float = attrs.field(converter=_e_min)
    b: float = attrs.field(converter=_b)

    smooth = True  # the impulse is along n (granflow.testing checks it)

    def normal_restitution(self, gn, since_a, since_b):
        """The declared law, checked against the kernel by granflow.testing's
        ``check_collision``: e(v) at the approach speed v = -gn."""
        return float(restitution(self.e_min, self.b, -gn))

    @property
    def dissipative(self):
        return self.e_min < 1.0 and self.b > 0.0

    def params(self):
        return np.array([self.e_min, self.b])

    def kernels(self):
        return RuleKernels(velocity_restitution_impulse)

    def to_dict(self):
        return {"type": "VelocityDependentRestitution", "e_min": self.e_min, "b": self.b}


__all__ = ["VelocityDependentRestitution", "restitution"]
