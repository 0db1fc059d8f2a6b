"""``MeanAngularVelocity``: <omega> over bodies and snapshots (paper section 3.6).

Counter-clockwise positive: a fluid element in the shear flow v_x = shear_rate y
rotates at -shear_rate / 2. ``omega_scaled`` = <omega> / (-shear_rate / 2) is 1 for
bodies turning with the fluid (nan without shear). The spread across the channel is in
``Profiles``. The mean is over the bodies that spin (``Scene.spins``: all of them but a
mixture's smooth disks, whose spin no collision changes).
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
        """Only bodies with a rotational degree of freedom (``Scene.spins``)."""
        return scene.spinning

    def start(self, scene, state):
        super().start(scene, state)
        spins = np.array(scene.spins)
        self._spinning = None if spins.all() else spins[np.asarray(state.species)]

    def sample(self, state):
        super().sample(state)
        omega = np.asarray(state.angular_velocities, dtype=float)
        if self._spinning is not None:
            omega = omega[self._spinning]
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
