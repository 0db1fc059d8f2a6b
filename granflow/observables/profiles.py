"""``Profiles``: area fraction, v_x, omega, temperatures and stress in slabs across y.

The box height is cut into ``slabs`` equal slabs (the paper's 10 bins, figure 3); a
body belongs to the slab of its centre of mass. Per snapshot and slab b (n_b bodies,
slab area A_b = lx ly / slabs):

    area_fraction_b = <n_b> A_body / A_b
    v_x_b = <sum_b v_x> / <n_b>       (lab frame: the shear profile itself)
    omega_b = <sum_b omega> / <n_b>
    T_x,b = <sum_b m v'_x^2> / <dof_b>,  T_y,b likewise,  T_omega,b = <sum_b I omega'^2> / <n_b>
    T_b = (T_x,b + T_y,b + T_omega,b) / 3   ((T_x,b + T_y,b) / 2 for bodies that do
                                              not spin, ``Scene.spins``: no omega profiles)

with v' and omega' as in ``kinematics`` (by default about the run's mean profile and
mean angular velocity; dof_b = n_b, or n_b - 1 about each snapshot's slab means), as
ratios of time averages, so empty slabs do no harm.

In a mixture (a ``Species`` shape) the sums run over the species, each body with its own
mass, inertia and area and each species' fluctuations about its own means; omega and
T_omega are over the bodies that spin (``Scene.spins``), and where some do not, T_b is
the fluctuation energy per degree of freedom, (sum m v'^2 + sum I omega'^2) /
(2 dof_b + n_spinning,b), as for the whole box (``kinematics``).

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
from ..shapes.species import Species, body_masses
from .base import ANGULAR_VELOCITY, LENGTH, STRESS, TEMPERATURE, VELOCITY
from .collisional import heights_at_collisions
from .fluctuating import SlabObservable
from .kinematics import fluctuation_sums, slab_index, species_part
from .shared import ensure

STRESS_COMPONENTS = ("xx", "xy", "yx", "yy")


@attrs.define(eq=False, slots=False)
class Profiles(SlabObservable):
    """Profiles across y, one value per slab (the paper's figure 3).

    Parameters: ``slabs`` (here also the profiles' resolution) and ``mean``, as for
    ``SlabObservable``.
    """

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

    def sample(self, state, shared=None):
        shared = ensure(shared, self.scene, state=state)
        super().sample(state, shared)
        self._record(vx=np.bincount(shared.slab_index(self.slabs),
                                    weights=state.velocities[:, 0], minlength=self.slabs))

    def collisions(self, log, duration, shared=None):
        """Record c_ab per slab: f (sum over the collisions with body i in the slab of
        r_a J_b + the same sum for body j), f = 1 / (2 A_b t)."""
        super().collisions(log, duration)
        nb = self.slabs
        shape = self.scene.shape
        mass = (body_masses(shape, self.last_state.species) if isinstance(shape, Species)
                else shape.mass)
        yi, yj = heights_at_collisions(self.last_state, log, mass)
        f = 0.5 / (self.slab_area * duration)
        shared = ensure(shared, self.scene, log=log, duration=duration)
        products = shared.stress_products().ravel()   # rows: STRESS_COMPONENTS
        rows = nb * np.arange(len(STRESS_COMPONENTS))[:, None]
        per_slab = [np.bincount((slab_index(y, self.box[1], nb) + rows).ravel(),
                                weights=products, minlength=rows.size * nb).reshape(-1, nb)
                    for y in (yi, yj)]
        total = f * (per_slab[0] + per_slab[1])
        self._record(**{f"c{k}": total[row] for row, k in enumerate(STRESS_COMPONENTS)})

    def resolve_cut(self, cut="auto", keys=None):
        """``cut``, or the largest MSER cut of the snapshot temperatures and the
        collisional pressure."""
        s = self.series()
        if not s or not isinstance(cut, str):
            return statistics.resolve_cut(cut)
        pressure = (s["cxx"] + s["cyy"]).sum(axis=1)
        return max(super().resolve_cut(cut, keys=[]), statistics.resolve_cut(cut, pressure))

    def _kinetic_sums(self, cut):
        """(samples, slabs) sums over the species (one for a plain shape), each species'
        fluctuations about its own means (``kinematics``): ``n`` bodies, ``dof``, ``a``
        their area, ``kxx``, ``kxy``, ``kyy`` the sums of m v'_a v'_b with each body's
        mass, and over the bodies that spin (``Scene.spins``) ``nw`` their number, ``w``
        the sum of omega and ``kww`` that of I omega'^2."""
        scene, slab = self.scene, self.slab_series()
        if isinstance(scene.shape, Species):
            groups = [(member, spins, species_part(slab, k)) for k, (member, spins)
                      in enumerate(zip(scene.shape.members, scene.spins))]
        else:
            groups = [(scene.shape, scene.spinning, slab)]
        out = {}
        for member, spins, sums in groups:
            f = fluctuation_sums(sums, self.mean, cut)
            on = 1.0 if spins else 0.0
            part = {"n": f["n"], "dof": f["dof"], "a": member.area * f["n"],
                    "kxx": member.mass * f["xx"], "kxy": member.mass * f["xy"],
                    "kyy": member.mass * f["yy"], "nw": on * f["n"], "w": on * sums["om1"],
                    "kww": on * member.moment_of_inertia * f["ww"]}
            for key, value in part.items():
                out[key] = out[key] + value if key in out else value
        return out

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        s = {**self.series(), **self._kinetic_sums(c)}
        nb = self.slabs
        a_slab = self.slab_area
        rot = self.scene.spinning

        def profile(f, keys):
            ests = [statistics.function_of_means(f, [s[k][:, b] for k in keys], c)
                    for b in range(nb)]
            return statistics.Estimate(
                np.array([e.value for e in ests]), np.array([e.error for e in ests]),
                ests[0].n_samples if ests else 0, c, np.nan,
                all(e.converged for e in ests), any(e.trending for e in ests))

        out = {"y": statistics.Estimate(self.centres, np.zeros(nb), self.n_samples, c)}
        out["area_fraction"] = profile(lambda a: a / a_slab, ["a"])
        out["v_x"] = profile(lambda v, n: v / n, ["vx", "n"])
        out["T_x"] = profile(lambda k, d: k / d, ["kxx", "dof"])
        out["T_y"] = profile(lambda k, d: k / d, ["kyy", "dof"])
        if rot:
            out["omega"] = profile(lambda w, n: w / n, ["w", "nw"])
            out["T_w"] = profile(lambda k, n: k / n, ["kww", "nw"])
            if all(self.scene.spins):
                out["T"] = profile(lambda x, y, w, d, n: (x / d + y / d + w / n) / 3.0,
                                   ["kxx", "kyy", "kww", "dof", "nw"])
            else:   # the fluctuation energy per degree of freedom (kinematics)
                out["T"] = profile(lambda x, y, w, d, n: (x + y + w) / (2.0 * d + n),
                                   ["kxx", "kyy", "kww", "dof", "nw"])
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
