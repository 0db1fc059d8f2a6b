"""The abstract ``Boundary``: the periodic images of the box and the mean flow.

Convention (both built-ins): the box is [0, lx) x [0, ly); the image row ky (an
integer) of a body at (x, y) with velocity (vx, vy) sits at
(x + ky * shear_offset + kx * lx, y + ky * ly) and moves with (vx + ky * shear_rate * ly, vy).
The shear offset grows as shear_rate * ly * t and is kept in [0, lx). The streaming
(mean) velocity is v_x = shear_rate * (y - ly / 2), v_y = 0.

Kernel contract: ``boundary.kernels()`` returns ``BoundaryKernels(image)`` with the
module-level ``numba.njit`` function
``image(bp, lx, ly, offset, ky) -> (sx, sy, svx)``: the position shift (sx, sy) and
x-velocity shift svx of image row ky (before the kx * lx wrap). ``bp`` =
``boundary.params()``, whose first entry is the shear rate (0 for a periodic box).
``boundary.sheared`` says whether the engine must compile the moving offset.
"""

import abc
from typing import Callable, NamedTuple

import numpy as np


class BoundaryKernels(NamedTuple):
    """The compiled image function of a boundary (see the module docstring)."""

    image: Callable


class Boundary(abc.ABC):
    """Images and mean flow of a 2D periodic box. Subclasses are attrs classes.

    The kernel contract (the ``image`` function ``kernels()`` returns) is in the module
    docstring of ``granflow.boundaries.base`` and in docs/kernels.md; the geometry of
    the images is in docs/conventions.md, "Boundaries".

    Attributes
    ----------
    shear_rate : float
        Velocity gradient d v_x / d y of the mean flow (1 / time); 0 without shear.
    sheared : bool
        True if image rows slide (the engine then compiles the shear offset).
    """

    component_kind = "boundary"  # what granflow.registry files it under

    @property
    @abc.abstractmethod
    def shear_rate(self) -> float:
        """Velocity gradient d v_x / d y of the mean flow (1 / time)."""

    @property
    def sheared(self) -> bool:
        """True if image rows slide (the engine then compiles the shear offset)."""
        return self.shear_rate != 0.0

    @abc.abstractmethod
    def params(self) -> np.ndarray:
        """The parameters handed to the kernel.

        Returns
        -------
        numpy.ndarray
            Flat float64 array; entry 0 is the shear rate.
        """

    @abc.abstractmethod
    def kernels(self) -> BoundaryKernels:
        """The compiled image function."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """A JSON-able description of the boundary.

        Returns
        -------
        dict
            ``{"type": <class name>, ...}``; ``granflow.boundaries.from_dict`` rebuilds
            it.
        """

    def streaming_velocity(self, y, box):
        """Mean flow v_x at height y: shear_rate (y - ly / 2).

        Parameters
        ----------
        y : float or array_like
            Heights (D).
        box : array_like
            (lx, ly).

        Returns
        -------
        float or numpy.ndarray
            v_x of the mean flow at each height.
        """
        return self.shear_rate * (np.asarray(y) - 0.5 * box[1])

    def separation(self, ri, rj, box, shear_offset):
        """Minimum-image separation ri - rj across the (sheared) images.

        Parameters
        ----------
        ri, rj : array_like
            Positions, (n, 2) or (2,).
        box : array_like
            (lx, ly).
        shear_offset : float
            x shift of the image row above (``State.shear_offset``).

        Returns
        -------
        numpy.ndarray
            (n, 2) separations.
        """
        d = np.array(ri, dtype=float) - np.asarray(rj, dtype=float)
        d = np.atleast_2d(d)
        ky = np.round(d[:, 1] / box[1])
        d[:, 1] -= ky * box[1]
        d[:, 0] -= ky * shear_offset
        d[:, 0] -= np.round(d[:, 0] / box[0]) * box[0]
        return d
