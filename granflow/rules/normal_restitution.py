"""``NormalRestitution(e)``: smooth inelastic impact, eq. (2.1)-(2.2) of the paper.

With g the relative velocity of the contact points (eq. 2.1) and n the unit normal
along the line joining the centres of the two touching disks, the normal part is
reversed and scaled, n . g' = -e n . g, by a purely normal impulse (smooth bodies: no
friction) P = J n on body a (and -P on b) with

    J = -(1 + e) (g . n) / (1/m_a + 1/m_b + (ca x n)^2 / I_a + (cb x n)^2 / I_b)   (2.2)

(the paper's 2/m for equal masses). The kinetic energy lost is
(1 - e^2) (g . n)^2 / (2 K), K the denominator of J. The paper also writes
(I - n n) . g' = (I - n n) . g; with the impulse (2.2) that holds only for contacts
whose arms are parallel to n (disks): off-centre, the spin the normal impulse creates
changes the tangential contact velocity too. This rule implements (2.2).
"""

import attrs
import numba as nb
import numpy as np

from .._validate import finite
from ..errors import ParameterError
from .base import CollisionRule, RuleKernels


@nb.njit
def normal_restitution_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay,
                               cbx, cby, gx, gy, since_a, since_b):
    """Impulse on a for normal restitution e = rp[0] (eq. 2.2)."""
    return normal_impulse(rp[0], inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx,
                          cby, gx, gy)


@nb.njit
def normal_impulse(e, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx, gy):
    """The impulse J n on a of eq. (2.2) for restitution e."""
    gn = gx * nx + gy * ny
    arm_a = cax * ny - cay * nx
    arm_b = cbx * ny - cby * nx
    k = inv_ma + inv_mb + arm_a * arm_a * inv_ia + arm_b * arm_b * inv_ib
    j = -(1.0 + e) * gn / k
    return j * nx, j * ny


def _restitution(e):
    e = finite("restitution e", e)
    if not 0.0 < e <= 1.0:
        raise ParameterError(
            f"restitution e must be in (0, 1], got {e!r}: e = 1 is elastic, the paper "
            "uses 0.6 <= e <= 0.99")
    return e


@attrs.frozen
class NormalRestitution(CollisionRule):
    """Smooth bodies with a normal coefficient of restitution (paper eq. 2.1-2.2).

    The impulse on a is J n with J = -(1 + e) g.n / (1/m_a + 1/m_b + (ca x n)^2 / I_a
    + (cb x n)^2 / I_b) (docs/conventions.md, "Collisions").

    Parameters
    ----------
    e : float
        Coefficient of restitution, in (0, 1]; 1 is elastic.
    """

    e: float = attrs.field(converter=_restitution)

    smooth = True  # the impulse is along n

    def normal_restitution(self, gn, since_a, since_b):
        """The declared law: n . g' = -e n . g for every contact."""
        return self.e

    @property
    def dissipative(self):
        return self.e < 1.0

    def params(self):
        return np.array([self.e])

    def kernels(self):
        return RuleKernels(normal_restitution_impulse)

    def to_dict(self):
        return {"type": "NormalRestitution", "e": self.e}
