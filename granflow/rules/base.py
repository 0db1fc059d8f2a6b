"""The abstract ``CollisionRule``: the impulse exchanged at a contact.

Kernel contract: ``rule.kernels()`` returns ``RuleKernels(impulse)`` with the
module-level ``numba.njit`` function

``impulse(rp, inv_ma, inv_mb, inv_ia, inv_ib, nx, ny, cax, cay, cbx, cby, gx, gy,
since_a, since_b) -> (px, py)``

``rp`` = ``rule.params()``; inverse masses and moments of inertia of bodies a and b;
``n`` the unit normal from b into a; ``ca``, ``cb`` the contact point relative to each
centre of mass; ``g`` the relative velocity of the contact points, (v_a + w_a x ca) -
(v_b + w_b x cb), before the collision; ``since_a``, ``since_b`` the time since each
body's previous collision (inf if none), for history-dependent rules. It returns the impulse P on a (-P acts on b),
applied at the contact point: v_a += P / m_a, w_a += (ca x P) / I_a, and the same with
-P for b. It is called only for approaching pairs (g . n < 0). Linear momentum and
angular momentum about any fixed point are then conserved by construction; the kinetic
energy change is dE = P . g + 1/2 (|P|^2 / m_a + |P|^2 / m_b + (ca x P)^2 / I_a +
(cb x P)^2 / I_b), which the engine records (as ``energy_lost = -dE``).

``rule.dissipative`` says whether the rule can lose energy (the engine compiles energy
bookkeeping only then).

Declared law (optional, checked by ``granflow.testing.check_collision`` against the
compiled kernel): ``rule.normal_restitution(gn, since_a, since_b)`` returns the
coefficient e the rule promises for a contact whose normal contact velocity before
the collision is gn = n . g < 0 (with the same ``since_a``, ``since_b`` as the
kernel), so that n . g' = -e n . g afterwards; ``None`` (the default) declares no law.
``rule.smooth`` (default False) promises a purely normal impulse, P parallel to n.
A rule that declares neither gets the conservation checks only.
"""

import abc
from typing import Callable, NamedTuple

import numpy as np


class RuleKernels(NamedTuple):
    """The compiled function of a collision rule (see the module docstring)."""

    impulse: Callable


class CollisionRule(abc.ABC):
    """The law of impact at a contact. Subclasses are attrs classes.

    The kernel contract (the ``impulse`` function ``kernels()`` returns, its arguments
    and what it must conserve) is in the module docstring of ``granflow.rules.base``
    and in docs/kernels.md.

    Attributes
    ----------
    dissipative : bool
        True if a collision can lose kinetic energy (the engine compiles the energy
        bookkeeping only then).
    smooth : bool
        Class attribute: True if the impulse is always along the normal (checked by
        ``granflow.testing.check_collision``). Default False.
    """

    component_kind = "rule"  # what granflow.registry files it under

    @property
    @abc.abstractmethod
    def dissipative(self) -> bool:
        """True if a collision can lose kinetic energy."""

    @abc.abstractmethod
    def params(self) -> np.ndarray:
        """The parameters handed to the kernel.

        Returns
        -------
        numpy.ndarray
            Flat float64 array, the kernel's ``rp``.
        """

    @abc.abstractmethod
    def kernels(self) -> RuleKernels:
        """The compiled impulse of this rule type.

        Returns
        -------
        RuleKernels
            ``impulse``: a module-level ``numba.njit`` function.
        """

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """A JSON-able description of the rule.

        Returns
        -------
        dict
            ``{"type": <class name>, ...}``; ``granflow.rules.from_dict`` rebuilds it.
        """

    #: True if the impulse is always along the normal (smooth bodies: no friction).
    smooth: bool = False

    def normal_restitution(self, gn: float, since_a: float, since_b: float):
        """The restitution e this rule promises: n . g' = -e gn.

        Parameters
        ----------
        gn : float
            Normal contact velocity n . g < 0 before the collision.
        since_a, since_b : float
            Time since each body's previous collision (inf if none), as the kernel
            receives them.

        Returns
        -------
        float or None
            e, or ``None`` (this default) if the rule declares no such law; it then
            gets only the conservation checks of ``granflow.testing``.
        """
        return None
