"""``PaperRatios``: the scaled quantities of the paper's figures 7-15.

From per-sample T (``GranularTemperature``'s definition), nu (``CollisionFrequency``),
the total pressure tensor P (``Stress``), the area fraction phi = N A_body / (lx ly),
the restitution e (``scene.rule.e``) and the shear rate gamma:

    T_phi2_1me2            = T phi^2 (1 - e^2)                       (figure 7a)
    nu_over_phi_sqrtT      = nu / (phi sqrt T)                       (figures 9b, 10)
    p_over_T               = p / T                                   (figures 11a, 12)
    p_over_nu_sqrtT        = p / (nu sqrt T)                         (figure 11b)
    sxy_over_p_sqrt_1me2   = s_xy / (p sqrt(1 - e^2))                (figure 13b)
    D_prime                = s_xy gamma / ((1 - e^2) phi^2 T^(3/2))  (figure 15a)
    D_double_prime         = s_xy gamma / ((1 - e^2) phi nu T)       (figure 15b)

with p = (P_xx + P_yy) / 2 and s_xy = -(P_xy + P_yx) / 2 (the symmetric shear stress,
positive for a positive shear rate). D' and D'' use the shear work s_xy gamma, which is
the dissipation rate per unit area in a steady state (section 3.5; the text writes
mu gamma = s_xy, the figure caption s_xy gamma: equal for gamma = 1, and the caption's
form is the dissipation rate). Units are those of the paper: D = m = 1 (the ratios are
then numbers). Quantities with (1 - e^2) are nan for elastic or unknown e.

Errors: the delta method on the time averages (``statistics.function_of_means``: the
ratio of the means, with the blocking error of the linearised per-sample series), not
the mean of per-sample ratios, which is biased by the noise of the denominators.
"""

import math

import attrs

from ..statistics import function_of_means as fm
from .collisional import collision_frequency
from .fluctuating import SlabObservable
from .kinematics import (area_fraction, kinetic_stress_series, restitution,
                         scene_total_temperature)
from .shared import ensure

KEYS = ("T_phi2_1me2", "nu_over_phi_sqrtT", "p_over_T", "p_over_nu_sqrtT",
        "sxy_over_p_sqrt_1me2", "D_prime", "D_double_prime")


@attrs.define(eq=False, slots=False)
class PaperRatios(SlabObservable):
    """The paper's dimensionless ratios of stress, temperature and collision frequency.

    Parameters: ``slabs`` and ``mean``, as for ``SlabObservable``.
    """

    name = "ratios"
    published = {"T_phi2_1me2": "T phi^2 (1 - e^2)", "nu_over_phi_sqrtT": "nu / (phi sqrt T)",
                 "p_over_T": "p / T", "p_over_nu_sqrtT": "p / (nu sqrt T)",
                 "sxy_over_p_sqrt_1me2": "sxy / (p sqrt(1 - e^2))",
                 "D_prime": "sxy gamma / ((1 - e^2) phi^2 T^1.5)",
                 "D_double_prime": "sxy gamma / ((1 - e^2) phi nu T)"}
    needs = "both"

    def collisions(self, log, duration, shared=None):
        super().collisions(log, duration)
        shared = ensure(shared, self.scene, log=log, duration=duration)
        xx, xy, yx, yy = shared.collisional_stress(self.area)
        self._record(nu=collision_frequency(log, self.n, duration),
                     col_xx=xx, col_xy=xy, col_yx=yx, col_yy=yy)

    def result(self, cut="auto"):
        self._check_samples()
        c = self.resolve_cut(cut)
        s = self.series()
        slab, shape = self.slab_series(), self.scene.shape
        kxx, kxy, kyy = kinetic_stress_series(slab, shape, self.area, self.mean, c)
        T = scene_total_temperature(slab, self.scene, self.mean, c)
        phi = area_fraction(self.scene, self.last_state)
        e = restitution(self.scene)
        q = 1.0 - e * e if (math.isfinite(e) and e < 1.0) else math.nan
        g = self.scene.boundary.shear_rate
        p = 0.5 * (kxx + s["col_xx"] + kyy + s["col_yy"])
        sxy = -(kxy + 0.5 * (s["col_xy"] + s["col_yx"]))
        nu = s["nu"]
        return {
            "T_phi2_1me2": fm(lambda t: t * phi ** 2 * q, [T], c),
            "nu_over_phi_sqrtT": fm(lambda n, t: n / (phi * math.sqrt(t)), [nu, T], c),
            "p_over_T": fm(lambda pp, t: pp / t, [p, T], c),
            "p_over_nu_sqrtT": fm(lambda pp, n, t: pp / (n * math.sqrt(t)), [p, nu, T], c),
            "sxy_over_p_sqrt_1me2": fm(lambda sx, pp: sx / (pp * math.sqrt(q)), [sxy, p], c),
            "D_prime": fm(lambda sx, t: sx * g / (q * phi ** 2 * t ** 1.5), [sxy, T], c),
            "D_double_prime": fm(lambda sx, n, t: sx * g / (q * phi * n * t), [sxy, nu, T], c),
        }
