"""``Profiles``: area fraction, v_x, omega, temperatures and stress in slabs across y.

The box height is cut into ``slabs`` equal slabs (the paper's 10 bins, figure 3); a
body belongs to the slab of its centre of mass. Per snapshot and slab b (n_b bodies,
slab area A_b = lx ly / slabs):

    area_fraction_b = <n_b> A_body / A_b
    v_x_b = <sum_b v_x> / <n_b>       (lab frame: the shear profile itself)
    omega_b = <sum_b omega> / <n_b>
    T_x,b = <sum_b m v'_x^2> / <dof_b>,  T_y,b likewise,  T_omega,b = <sum_b I omega'^2> / <n_b>
    T_b = (T_x,b + T_y,b + T_omega,b) / 3   ((T_x,b + T_y,b) / 2 for shapes that do not rotate)

with v' and omega' as in ``kinematics`` (the shear profile and the slab means of the
snapshot removed, omega' about the snapshot's mean) and dof_b = n_b - 1 when slab means
are removed (ratios of time averages, so empty slabs do no harm).

Stress per slab, positive in compression: kinetic part <sum_b m v'_a v'_b> <n_b> /
(<dof_b> A_b); collisional part: each collision's r_a J_b / (A_b t) is split half and
half between the slabs of the two bodies' centres **at the instant of the collision**.
Those heights are not in the log; they are replayed exactly from the state at the start
of the interval, the times and the impulses (``collisional.heights_at_collisions``).
The mean of the slab profiles of the collisional part is exactly the box's P^c.

Series are 2D, (samples, slabs). Results are ``Estimate``s whose value and error are
arrays over the slabs (``y`` gives the slab centres), each with the delta-method error.
"""

import attrs
import numpy as np

from .. import statistics
from .base import ANGULAR_VELOCITY, LENGTH, STRESS, TEMPERATURE, VELOCITY, Observable
from .collisional import heights_at_collisions
from .kinematics import angular_fluctuations, peculiar_velocities, slab_index

STRESS_COMPONENTS = ("xx", "xy", "yx", "yy")


@attrs.define(eq=False, slots=False)
class Profiles(Observable):
    """Profiles across y in ``slabs`` slabs; ``local_mean`` as in ``GranularTemperature``."""

    slabs: int = attrs.field(default=10, converter=int)
    local_mean: bool = True

    name = "profiles"
    needs = "both"
    units = {"y": LENGTH, "v_x": VELOCITY, "omega": ANGULAR_VELOCITY,
             "T": TEMPERATURE, "T_x": TEMPERATURE, "T_y": TEMPERATURE,
             "T_w": TEMPERATURE, "p": STRESS, "shear_stress": STRESS,
             **{f"P_{c}": STRESS for c in STRESS_COMPONENTS}}

    @property
    def centres(self):
        """Slab centres in y (after ``start``)."""
        ly = self.box[1]
        return (np.arange(self.slabs) + 0.5) * ly / self.slabs

    @property
    def slab_area(self):
        return self.area / self.slabs

    def sample(self, state):
        super().sample(state)
        nb = self.slabs
        shape = self.scene.shape
        b = slab_index(state.positions[:, 1], state.box[1], nb)
        v, _ = peculiar_velocities(state, self.scene.boundary, nb, self.local_mean)
        w = angular_fluctuations(state)
        count = np.bincount(b, minlength=nb).astype(float)

        def per(weights):
            return np.bincount(b, weights=weights, minlength=nb)

        dof = np.maximum(count - 1.0, 0.0) if self.local_mean else count
        m = shape.mass
        self._record(n=count, dof=dof, vx=per(state.velocities[:, 0]),
                     w=per(state.angular_velocities), kxx=per(m * v[:, 0] ** 2),
                     kxy=per(m * v[:, 0] * v[:, 1]), kyy=per(m * v[:, 1] ** 2),
                     kww=per(shape.moment_of_inertia * w ** 2))

    def collisions(self, log, duration):
        super().collisions(log, duration)
        nb = self.slabs
        yi, yj = heights_at_collisions(self.last_state, log, self.scene.shape.mass)
        bi = slab_index(yi, self.box[1], nb)
        bj = slab_index(yj, self.box[1], nb)
        f = 0.5 / (self.slab_area * duration)
        r, jm = log.separation, log.impulse
        comps = {"xx": r[:, 0] * jm[:, 0], "xy": r[:, 0] * jm[:, 1],
                 "yx": r[:, 1] * jm[:, 0], "yy": r[:, 1] * jm[:, 1]}
        self._record(**{f"c{k}": f * (np.bincount(bi, weights=x, minlength=nb)
                                      + np.bincount(bj, weights=x, minlength=nb))
                        for k, x in comps.items()})

    def resolve_cut(self, cut="auto", keys=None):
        """``cut``, or the largest MSER cut of the slab-summed kinetic energies and
        collisional pressure."""
        s = self.series()
        if not s:
            return statistics.resolve_cut(cut)
        totals = [s[k].sum(axis=1) for k in ("kxx", "kyy", "kww")]
        totals.append((s["cxx"] + s["cyy"]).sum(axis=1))
        return statistics.resolve_cut(cut, *totals)

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        s = self.series()
        nb = self.slabs
        a_body = self.scene.shape.area
        a_slab = self.slab_area
        rot = type(self.scene.shape).rotating

        def profile(f, keys):
            ests = [statistics.function_of_means(f, [s[k][:, b] for k in keys], c)
                    for b in range(nb)]
            return statistics.Estimate(
                np.array([e.value for e in ests]), np.array([e.error for e in ests]),
                ests[0].n_samples if ests else 0, c, np.nan,
                all(e.converged for e in ests))

        out = {"y": statistics.Estimate(self.centres, np.zeros(nb), self.n_samples, c)}
        out["area_fraction"] = profile(lambda n: n * a_body / a_slab, ["n"])
        out["v_x"] = profile(lambda v, n: v / n, ["vx", "n"])
        out["omega"] = profile(lambda w, n: w / n, ["w", "n"])
        out["T_x"] = profile(lambda k, d: k / d, ["kxx", "dof"])
        out["T_y"] = profile(lambda k, d: k / d, ["kyy", "dof"])
        out["T_w"] = profile(lambda k, n: k / n, ["kww", "n"])
        if rot:
            out["T"] = profile(lambda x, y, w, d, n: (x / d + y / d + w / n) / 3.0,
                               ["kxx", "kyy", "kww", "dof", "n"])
        else:
            out["T"] = profile(lambda x, y, d: (x / d + y / d) / 2.0, ["kxx", "kyy", "dof"])
        for comp in STRESS_COMPONENTS:
            kk = "kxy" if comp == "yx" else f"k{comp}"
            out[f"P_{comp}"] = profile(lambda k, n, d, col: k * n / (d * a_slab) + col,
                                       [kk, "n", "dof", f"c{comp}"])
        out["p"] = profile(
            lambda kx, ky, n, d, cx, cy: 0.5 * ((kx + ky) * n / (d * a_slab) + cx + cy),
            ["kxx", "kyy", "n", "dof", "cxx", "cyy"])
        out["shear_stress"] = profile(
            lambda k, n, d, cxy, cyx: -(k * n / (d * a_slab) + 0.5 * (cxy + cyx)),
            ["kxy", "n", "dof", "cxy", "cyx"])
        return out
