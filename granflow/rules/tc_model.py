"""``TCModel(rule, contact_time)``: Luding & McNamara's TC model (1998).

A collision is elastic (e = 1) when either body collided less than ``contact_time``
ago, and follows ``rule`` otherwise. It removes inelastic collapse (the infinitely
many collisions in finite time of dense or strongly inelastic systems) while changing
nothing where collisions are rarer than 1 / contact_time per body. Units: time.
Implemented for ``NormalRestitution`` rules.
"""

import attrs
import numba as nb
import numpy as np

from .._validate import positive
from ..errors import ParameterError
from ..registry import rebuild
from .base import CollisionRule, RuleKernels
from .normal_restitution import NormalRestitution, normal_impulse


@nb.njit
def tc_impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx, gy,
               since_a, since_b):
    """Normal restitution rp[0], elastic if min(since_a, since_b) < contact time rp[1]."""
    e = 1.0 if min(since_a, since_b) < rp[1] else rp[0]
    return normal_impulse(e, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby,
                          gx, gy)


def _normal_rule(rule):
    if not isinstance(rule, NormalRestitution):
        raise ParameterError(
            f"TCModel wraps a NormalRestitution rule, got {rule!r}; write a rule of your "
            "own for other impact laws")
    return rule


@attrs.frozen
class TCModel(CollisionRule):
    """The TC model (Luding & McNamara 1998): ``rule``, made elastic within
    ``contact_time`` of a body's previous collision.

    The standard remedy for inelastic collapse (docs/engine.md, "Inelastic collapse").

    Parameters
    ----------
    rule : NormalRestitution
        The rule applied to every other collision.
    contact_time : float
        > 0, in the run's time unit; typical values are 1e-6 to 1e-3 of the mean free
        time.
    """

    rule: NormalRestitution = attrs.field(validator=lambda s, a, v: _normal_rule(v))
    contact_time: float = attrs.field(converter=lambda t: positive(
        "contact_time", t, "Typical values are 1e-6 to 1e-3 of the mean free time."))

    smooth = True  # the impulse is along n

    def normal_restitution(self, gn, since_a, since_b):
        """The declared law: e = 1 if either body collided less than ``contact_time``
        ago, else the wrapped rule's e."""
        if min(since_a, since_b) < self.contact_time:
            return 1.0
        return self.rule.normal_restitution(gn, since_a, since_b)

    @property
    def dissipative(self):
        return self.rule.dissipative

    def params(self):
        return np.array([self.rule.e, self.contact_time])

    def kernels(self):
        return RuleKernels(tc_impulse)

    def to_dict(self):
        return {"type": "TCModel", "rule": self.rule.to_dict(),
                "contact_time": self.contact_time}

    @classmethod
    def from_dict(cls, data):
        """Rebuild from ``to_dict()`` output (the wrapped rule through the registry)."""
        return cls(rebuild("rule", data["rule"]), data["contact_time"])
