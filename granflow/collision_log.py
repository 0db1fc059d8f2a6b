"""``CollisionLog``: every collision of an ``advance`` call, as numpy arrays."""

import attrs
import numpy as np


def _empty(shape, dtype=np.float64):
    return attrs.field(factory=lambda: np.zeros(shape, dtype=dtype))


@attrs.define(eq=False)
class CollisionLog:
    """Collisions in time order. Units: D = 1, m = 1.

    time (k,): absolute simulation time of each collision; i, j (k,): the bodies;
    impulse (k, 2): impulse on body i (on j it is minus this); separation (k, 2):
    centre of mass of i minus that of j at contact (minimum image); contact (k, 2):
    contact point relative to i's centre of mass; energy_lost (k,): kinetic energy
    lost (0 for elastic rules).
    """

    time: np.ndarray = _empty((0,))
    i: np.ndarray = _empty((0,), np.int64)
    j: np.ndarray = _empty((0,), np.int64)
    impulse: np.ndarray = _empty((0, 2))
    separation: np.ndarray = _empty((0, 2))
    contact: np.ndarray = _empty((0, 2))
    energy_lost: np.ndarray = _empty((0,))

    def __len__(self):
        return len(self.time)

    @classmethod
    def concatenate(cls, parts):
        """One log from consecutive pieces."""
        if not parts:
            return cls()
        return cls(*(np.concatenate([getattr(p, f.name) for p in parts])
                     for f in attrs.fields(cls)))
