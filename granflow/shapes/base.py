"""The abstract ``Shape``: geometry and inertia of one rigid hard body in 2D.

Kernel contract (docs/kernels.md; how the engine uses it: docs/engine.md and
docs/architecture.md). ``shape.kernels()`` returns a ``ShapeKernels``
named tuple of module-level ``numba.njit`` functions; the event loop captures them as
compile-time constants, so they must be importable by ``module.name`` (the loop's
generated source imports them; see ``granflow.codegen``). Parameters
travel as the flat float64 array ``shape.params()``; ``pa`` and ``pb`` below are the
arrays of bodies a and b. All relative quantities are "a minus b":
``rx, ry`` = position_a - position_b (centres of mass, one image chosen by the
caller), ``vx, vy`` = velocity_a - velocity_b. Angles in radians, counter-clockwise
positive; a body-frame point o sits at position + R(angle) o.

``time_to_contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb, t_max) -> float``
    Earliest t in [0, t_max] at which the bodies, moving freely
    (r(t) = r + v t, theta(t) = theta + omega t), first touch; ``inf`` if they do not.
    ``0.0`` if they overlap now and approach; overlapping and receding is not a contact
    (the stable rule of Bannerman et al. 2014). Must never step over a root.
``contact(pa, pb, rx, ry, vx, vy, tha, wa, thb, wb) -> (nx, ny, cax, cay, cbx, cby)``
    At contact (within the search's tolerance): the unit normal n pointing from b into a, and
    the contact point relative to a's and to b's centre of mass. Where two parts touch
    at once (a concave body), the one approaching, as found by ``time_to_contact``.
``gap(pa, pb, rx, ry, tha, thb) -> float``
    Signed surface separation (length): > 0 apart, 0 touching, < 0 overlapping. Used
    by overlap checks; its magnitude is exact for disks and disk unions.
``earliest_contact(pa, pb, tha, wa, cand, n_cand, t_max, work) -> (k, t)`` (optional)
    ``time_to_contact`` of body a against many candidates b at once: rows 0 ..
    n_cand - 1 of the float64 array ``cand`` hold [t_low, rx, ry, vx, vy, thb, wb, ...]
    (t_low a lower bound of that row's contact time, or <= 0 if none is known; columns
    from 7 on are the caller's, and ``cand`` is only read); body a's angle tha and
    angular velocity wa are shared, ``pb`` is every b's parameter array. ``work``:
    float64 scratch the engine gives, one row per row of ``cand`` and
    ``EARLIEST_CONTACT_WORK_COLS`` (16, below) columns, the most a kernel may use.
    Returns the row k that touches first in [0, t_max] (t_max >= 0) and its time t,
    where t equals ``time_to_contact`` of row k bit for bit and no row's
    ``time_to_contact`` is smaller (a t_low too large by some delta can make t up to
    delta late); (-1, inf) if none touches. ``None`` (the default): the engine calls
    ``time_to_contact`` per candidate.

A shape whose bodies never change how they touch when they spin (a disk) sets the
class attribute ``rotating = False`` and the engine compiles no rotation.
"""

import abc
import math
from typing import Callable, NamedTuple

import numba as nb
import numpy as np

# columns of the scratch array ``work`` the engine hands to ``earliest_contact``
EARLIEST_CONTACT_WORK_COLS = 16


@nb.njit
def no_earliest_contact(pa, pb, tha, wa, cand, n_cand, t_max, work):
    """Stands in for ``earliest_contact`` in loops of shapes without one (never called:
    the loop searches their candidates one ``time_to_contact`` at a time)."""
    return -1, math.inf


class ShapeKernels(NamedTuple):
    """The compiled functions of a shape (see the module docstring for signatures);
    ``earliest_contact`` is optional."""

    time_to_contact: Callable
    contact: Callable
    gap: Callable
    earliest_contact: Callable = None


class Shape(abc.ABC):
    """Geometry and inertia of one rigid hard body.

    Subclasses are attrs classes that validate their parameters in the constructor and
    provide the properties and methods below. The kernel contract (the functions
    ``kernels()`` returns and the layout of ``params()``) is in the module docstring of
    ``granflow.shapes.base`` and in docs/kernels.md.

    Attributes
    ----------
    rotating : bool
        Class attribute: False if the body's contacts never depend on its spin (a
        disk); the engine then compiles no rotation. Default True.
    area : float
        Exact area of the body (D^2).
    mass : float
        Mass of the body (m).
    moment_of_inertia : float
        About the centre of mass (m D^2).
    bounding_radius : float
        Largest distance from the centre of mass to a point of the body (D).
    """

    component_kind = "shape"  # what granflow.registry files it under

    rotating = True

    @property
    def oriented(self) -> bool:
        """True if the body's orientation matters: it is not rotationally symmetric, so
        its angle is observable (order parameter) and collisions can exert torque on it
        (rotational temperature, spin). Shapes that do not rotate are not oriented;
        others are unless a subclass says otherwise (a centred disk)."""
        return type(self).rotating

    @property
    @abc.abstractmethod
    def area(self) -> float:
        """Exact area of the body (length^2)."""

    @property
    @abc.abstractmethod
    def mass(self) -> float:
        """Mass of the body."""

    @property
    @abc.abstractmethod
    def moment_of_inertia(self) -> float:
        """Moment of inertia about the centre of mass (mass x length^2)."""

    @property
    @abc.abstractmethod
    def bounding_radius(self) -> float:
        """Largest distance from the centre of mass to a point of the body."""

    @abc.abstractmethod
    def params(self) -> np.ndarray:
        """The parameters handed to the kernels.

        Returns
        -------
        numpy.ndarray
            Flat float64 array starting ``[k, mass, moment_of_inertia,
            bounding_radius]`` (the engine reads these), then what the kernels read.
        """

    @abc.abstractmethod
    def kernels(self) -> ShapeKernels:
        """The compiled kernels of this shape type.

        Returns
        -------
        ShapeKernels
            ``time_to_contact``, ``contact``, ``gap`` and optionally
            ``earliest_contact``: module-level ``numba.njit`` functions.
        """

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """A JSON-able description of the shape.

        Returns
        -------
        dict
            ``{"type": <class name>, <parameter>: <value>, ...}``, from which
            ``granflow.shapes.from_dict`` rebuilds it.
        """

    @abc.abstractmethod
    def disks(self):
        """The disks that draw the body.

        Returns
        -------
        centres : numpy.ndarray
            (k, 2) body-frame centres (D).
        diameters : numpy.ndarray
            (k,) diameters (D).
        """
