"""``MeanAngularVelocity``: <omega> over bodies and snapshots (paper section 3.6).

Counter-clockwise positive: a fluid element in the shear flow v_x = shear_rate y
rotates at -shear_rate / 2. ``omega_scaled`` = <omega> / (-shear_rate / 2) is 1 for
bodies turning with the fluid (nan without shear). The spread across the channel is in
``Profiles``.
"""

import math

import attrs
import numpy as np

from .base import ANGULAR_VELOCITY, Observable


@attrs.define(eq=False, slots=False)
class MeanAngularVelocity(Observable):
    """<omega> per snapshot."""

    name = "angular_velocity"
    needs = "snapshots"
    units = {"omega_mean": ANGULAR_VELOCITY}
    published = {"omega_mean": "mean angular velocity (ccw positive)",
                 "omega_scaled": "<omega> / (-shear_rate / 2)"}
    renamed_series = {"omega": "omega_mean"}

    def applies_to(self, scene):
        """Only bodies with an orientation (``Shape.oriented``)."""
        return scene.shape.oriented

    def sample(self, state):
        super().sample(state)
        omega = np.asarray(state.angular_velocities, dtype=float)
        self._record(omega_mean=float(omega.sum()) / len(omega))

    def result(self, cut="auto"):
        self._check_samples()
        out = self._means(cut)
        g = self.scene.boundary.shear_rate
        w = out["omega_mean"]
        if g != 0.0:
            out["omega_scaled"] = attrs.evolve(w, value=w.value / (-0.5 * g),
                                               error=w.error / (0.5 * abs(g)))
        else:
            out["omega_scaled"] = attrs.evolve(w, value=math.nan, error=math.nan)
        return out
