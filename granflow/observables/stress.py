"""``Stress``: the pressure tensor, kinetic + collisional (paper section 3.4).

Sign: P is the pressure tensor, positive in compression (docs/conventions.md). Per
sample (interval of length t ending with the snapshot):

    P^k_ab = (1/A) (N / dof) sum_i m v'_a v'_b          (snapshot, ``kinematics``;
                                                         v' about the run's mean profile)
    P^c_ab = (1/(A t)) sum_collisions r_a J_b           (interval log, eq. 3.6)

r = centre-of-mass separation r_i - r_j, J = impulse on i (``collisional``). Results:
the components of P^k (``P_kin_*``), P^c (``P_col_*``) and P = P^k + P^c (``P_*``), and

    p = (P_xx + P_yy) / 2,
    s_xy = -P_xy, s_yx = -P_yx (the shear stress with the sign the paper reports:
        positive in a flow with positive shear rate),
    shear_stress = (s_xy + s_yx) / 2,
    shear_stress_over_p = shear_stress / p               (the paper's sigma_xy / p),
    normal_stress_difference = (P_xx - P_yy) / p,
    antisymmetry = 2 (s_xy - s_yx) / (s_xy + s_yx).

Errors of the ratios: delta method over the per-sample series.
"""

import attrs

from ..statistics import function_of_means, mean_with_error
from .base import STRESS
from .fluctuating import SlabObservable
from .kinematics import kinetic_stress_series
from .shared import ensure

COMPONENTS = ("xx", "xy", "yx", "yy")


def total_components(s):
    """dict component -> series of the total P, from the kin_*/col_* series of ``s``."""
    return {c: s["kin_" + ("xy" if c == "yx" else c)] + s["col_" + c] for c in COMPONENTS}


@attrs.define(eq=False, slots=False)
class Stress(SlabObservable):
    """The pressure tensor, kinetic and collisional parts (m / tau^2; positive in
    compression, docs/conventions.md, "Stress sign convention").

    Parameters: ``slabs`` (for the kinetic part's local mean velocity) and ``mean``, as
    for ``SlabObservable``.
    """

    name = "stress"
    published = {"p": "pressure (P_xx + P_yy) / 2",
                 "sxx": "normal stress P_xx (kinetic + collisional)",
                 "syy": "normal stress P_yy (kinetic + collisional)",
                 "sxy": "shear stress -P_xy", "syx": "shear stress -P_yx",
                 "shear_stress": "(sxy + syx) / 2",
                 "sxy_over_p": "(sxy + syx) / (2 p)", "N1_over_p": "(sxx - syy) / p",
                 "antisymmetry": "2 (sxy - syx) / (sxy + syx)"}
    needs = "both"

    def unit(self, key):
        if key.startswith("slab_"):
            return super().unit(key)
        return "1" if key in ("sxy_over_p", "N1_over_p", "antisymmetry") else STRESS

    def collisions(self, log, duration, shared=None):
        super().collisions(log, duration)
        shared = ensure(shared, self.scene, log=log, duration=duration)
        xx, xy, yx, yy = shared.collisional_stress(self.area)
        self._record(col_xx=xx, col_xy=xy, col_yx=yx, col_yy=yy)

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        m = self._means(c, keys=[f"col_{k}" for k in COMPONENTS])
        s = {**self.series(), **self.derived_series(c)}
        out = {}
        for k in ("xx", "xy", "yy"):
            out[f"P_kin_{k}"] = mean_with_error(s[f"kin_{k}"], c)
        for k in COMPONENTS:
            out[f"P_col_{k}"] = m[f"col_{k}"]
        tot = total_components(s)
        for k in COMPONENTS:
            out[f"P_{k}"] = mean_with_error(tot[k], c)
        out["sxx"], out["syy"] = out.pop("P_xx"), out.pop("P_yy")   # P_xx and P_yy
        xx, xy, yx, yy = (tot[k] for k in COMPONENTS)
        out["p"] = function_of_means(lambda a, d: 0.5 * (a + d), [xx, yy], c)
        out["sxy"] = function_of_means(lambda b: -b, [xy], c)
        out["syx"] = function_of_means(lambda b: -b, [yx], c)
        out["shear_stress"] = function_of_means(lambda b, cc: -0.5 * (b + cc), [xy, yx], c)
        out["sxy_over_p"] = function_of_means(
            lambda a, b, cc, d: -(b + cc) / (a + d), [xx, xy, yx, yy], c)
        out["N1_over_p"] = function_of_means(
            lambda a, d: 2.0 * (a - d) / (a + d), [xx, yy], c)
        out["antisymmetry"] = function_of_means(
            lambda b, cc: 2.0 * (b - cc) / (b + cc), [xy, yx], c)
        return out

    def derived_series(self, cut="auto"):
        """kin_xx, kin_xy, kin_yy: the kinetic pressure tensor per sample."""
        cut = self.resolve_cut(cut)
        xx, xy, yy = kinetic_stress_series(self.slab_series(), self.scene.shape, self.area,
                                           self.mean, cut)
        return {"kin_xx": xx, "kin_xy": xy, "kin_yy": yy}
