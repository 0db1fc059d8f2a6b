"""Two free bodies: when do they touch? (``Body``, ``time_to_contact``, ``gap``).

These call the same compiled shape kernels as the engine, so testing them tests the
engine's collision prediction. Relative quantities follow the Shape kernel contract
(a minus b); no boundary is involved.
"""

import math

import attrs
import numpy as np

from ._validate import finite, non_negative
from .codegen import specialised
from .errors import ParameterError
from .shapes import Disk, FusedDisks


def _vec2(value):
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"expected a finite 2-vector, got {value!r}")
    return arr


@attrs.frozen
class Body:
    """Position, velocity, angle (rad, ccw) and angular velocity (rad / time) of a body."""

    position: np.ndarray = attrs.field(converter=_vec2)
    velocity: np.ndarray = attrs.field(converter=_vec2)
    angle: float = attrs.field(default=0.0, converter=lambda x: finite("angle", x))
    angular_velocity: float = attrs.field(default=0.0, converter=lambda x: finite(
        "angular_velocity", x))

    def moved(self, t):
        """The body after free flight for time t."""
        return Body(self.position + self.velocity * t, self.velocity,
                    self.angle + self.angular_velocity * t, self.angular_velocity)


def pair_functions(shape):
    """Compiled pair queries of ``shape``'s kernels (module from shapes/pair_functions.py)."""
    k = shape.kernels()
    return specialised("shapes/pair_functions.py",
                       {"shape_time_to_contact": k.time_to_contact,
                        "shape_contact": k.contact, "shape_gap": k.gap}, {})


def _kernels(shape_a, shape_b):
    if type(shape_a) is type(shape_b):
        return pair_functions(shape_a)
    fused_like = (Disk, FusedDisks)
    if isinstance(shape_a, fused_like) and isinstance(shape_b, fused_like):
        # Disk shares the FusedDisks parameter layout
        return pair_functions(shape_a if isinstance(shape_a, FusedDisks) else shape_b)
    raise ParameterError(
        f"no contact kernel for a {type(shape_a).__name__} against a "
        f"{type(shape_b).__name__}: both bodies must be of one shape type")


def time_to_contact(shape_a, body_a, shape_b, body_b, t_max):
    """Earliest t in [0, t_max] at which the two freely moving bodies first touch.

    ``math.inf`` if they do not; ``0.0`` if some pair of their disks overlaps now and
    approaches (overlapping and receding is not a contact).
    """
    t_max = non_negative("t_max", t_max)
    k = _kernels(shape_a, shape_b)
    r = body_a.position - body_b.position
    v = body_a.velocity - body_b.velocity
    wa = body_a.angular_velocity if type(shape_a).rotating else 0.0
    wb = body_b.angular_velocity if type(shape_b).rotating else 0.0
    t = k.time_to_contact(shape_a.params(), shape_b.params(), r[0], r[1], v[0], v[1],
                          body_a.angle, wa, body_b.angle, wb, t_max)
    return float(t) if t <= t_max else math.inf


def gap(shape_a, body_a, shape_b, body_b):
    """Signed surface separation of the two bodies now (< 0 overlapping)."""
    k = _kernels(shape_a, shape_b)
    r = body_a.position - body_b.position
    return float(k.gap(shape_a.params(), shape_b.params(), r[0], r[1], body_a.angle,
                       body_b.angle))


def contact_geometry(shape_a, body_a, shape_b, body_b):
    """(normal from b into a, contact point relative to a, relative to b) at contact."""
    k = _kernels(shape_a, shape_b)
    r = body_a.position - body_b.position
    v = body_a.velocity - body_b.velocity
    nx, ny, cax, cay, cbx, cby = k.contact(
        shape_a.params(), shape_b.params(), r[0], r[1], v[0], v[1], body_a.angle,
        body_a.angular_velocity, body_b.angle, body_b.angular_velocity)
    return np.array([nx, ny]), np.array([cax, cay]), np.array([cbx, cby])
