"""The paper's statements checked against a study: every number and trend that Reddy,
Talbot & Kumaran (J. Fluid Mech. 2010, section 3 and the conclusions) state, beside
granflow's number with its error, and whether they agree.

``paper_checks(rows, fits)`` returns one ``Check`` per statement; ``write_checks``
writes them as a Markdown table (``checks.md`` of ``granflow study figures``,
``write_reproduction``), and
``seed_agreement`` compares the spread of a study's seeds with their blocking errors:
for two seeds of a scene, z = (x_1 - x_2) / sqrt(sigma_1^2 + sigma_2^2) is a unit
normal if the errors are right, so its root mean square across the scenes should be
1 (within about 1 / sqrt(2 scenes)). ``cost_figure`` draws where a study's CPU time
went. Units: D = m = 1, tau = 1 / shear rate; results are those of the study's table.

Every check says its criterion. Where the paper gives a range ("between 0.1 and
0.4"), a value agrees if it lies within the range widened by two of its standard
errors; where it gives a trend, the criterion is stated with the numbers.
"""

import math
import os

import attrs
import numpy as np

from .figures import QUANTITIES, Table, aspect_of, power_law_fits
from .plots import _matplotlib

#: the aspect ratios of dumbbells in the paper's grid (L/D 0, disks, have no S)
ASPECTS = (0.25, 0.5, 0.75, 1.0)


@attrs.frozen
class Check:
    """One statement of the paper: where (``section``), what it says (``paper``), what
    granflow finds (``granflow``, numbers with one standard error), the ``criterion``
    of agreement and the verdict ``agrees`` (None: not enough scenes to tell)."""

    section: str
    paper: str
    granflow: str
    criterion: str
    agrees: bool = None


def _value(row, key):
    """(value, error) of a quantity of a row (``figures.QUANTITIES`` or a column)."""
    q = QUANTITIES.get(key)
    if q is not None:
        return q(row)
    if row.get(key) is None or not math.isfinite(float(row[key])):
        return None
    return float(row[key]), float(row.get(f"{key}_err") or math.nan)


def _pm(v, digits=3):
    value, err = v
    return f"{value:.{digits}g} ± {err:.2g}"


def _where(row):
    ld = aspect_of(row)
    return (f"phi {row['area_fraction']:g}, {'disks' if ld == 0 else f'L/D {ld:g}'}, "
            f"e {row['restitution']:g}")


def _points(table, key, **fixed):
    """[(row, (value, error))] of the rows at ``fixed`` that have ``key``."""
    out = []
    for row in table.find(**fixed):
        v = _value(row, key)
        if v is not None:
            out.append((row, v))
    return out


def _extreme(points, largest=True):
    return max(points, key=lambda p: p[1][0]) if largest else \
        min(points, key=lambda p: p[1][0])


def _in_range(points, lo, hi, sigmas=2.0):
    """Whether every value lies in [lo, hi] widened by ``sigmas`` of its error."""
    return all(lo - sigmas * (e if math.isfinite(e) else 0.0) <= v
               <= hi + sigmas * (e if math.isfinite(e) else 0.0)
               for _, (v, e) in points)


def _range_text(points, key_text):
    lo, hi = _extreme(points, False), _extreme(points, True)
    return (f"{key_text} from {_pm(lo[1])} ({_where(lo[0])}) to {_pm(hi[1])} "
            f"({_where(hi[0])}), {len(points)} scenes")


def _ratio(a, b):
    """(a / b, error) of two (value, error) pairs."""
    r = a[0] / b[0]
    return r, abs(r) * math.hypot(a[1] / a[0], b[1] / b[0])


def _ratios(table, key, top, bottom):
    """[(row, (ratio, error))] of ``key`` between the rows at ``top`` and the row that
    differs from each only in the scene keys ``bottom`` (e.g. the same L/D and e at
    another phi)."""
    out = []
    for row, a in _points(table, key, **top):
        keys = {"aspect": aspect_of(row), "area_fraction": row["area_fraction"],
                "restitution": row["restitution"]}
        b = _points(table, key, **(keys | bottom))
        if b:
            out.append((row, _ratio(a, b[0][1])))
    return out


def _dumbbells(table):
    return Table([r for r in table.rows if aspect_of(r) > 0], table.runs, lambda _: None)


def _check_max_order(table):
    pts = _points(_dumbbells(table), "S")
    if not pts:
        return None
    row, v = _extreme(pts)
    return Check("3.1", "the order parameter S is at most about 0.5",
                 f"largest S = {_pm(v)} ({_where(row)}) of {len(pts)} scenes",
                 "largest S within 0.4 ... 0.6", 0.4 <= v[0] <= 0.6)


def _check_elastic_order(table, fits):
    ratios = []
    for ld in ASPECTS:
        for phi in sorted({r["area_fraction"] for r in table.rows}):
            near = _points(table, "S", aspect=ld, area_fraction=phi, restitution=0.98)
            far = _points(table, "S", aspect=ld, area_fraction=phi, restitution=0.6)
            if near and far:
                ratios.append((near[0][0], _ratio(near[0][1], far[0][1])))
    betas = _fit_rows(fits, "3.4")
    if not ratios or not betas:
        return None
    lo, hi = _extreme(ratios, False), _extreme(ratios)
    smallest = min(betas,
                   key=lambda f: f["exponent"] / max(f["exponent_err"], 1e-300))
    return Check("3.1", "S decreases to zero as e -> 1 (no ordering without shear), "
                 "as (1 - e^2)^(1/2) for nearly elastic particles",
                 f"S(e 0.98) / S(e 0.6) from {_pm(lo[1])} (phi "
                 f"{lo[0]['area_fraction']:g}, L/D {aspect_of(lo[0]):g}) to {_pm(hi[1])} "
                 f"(phi {hi[0]['area_fraction']:g}, L/D {aspect_of(hi[0]):g}); "
                 f"(1 - e^2)^(1/2) gives 0.25. Least significant beta of eq. 3.4: "
                 f"{smallest['exponent']:.3f} ± {smallest['exponent_err']:.2g} (phi "
                 f"{smallest['area_fraction']:g}, L/D {smallest['aspect']:g})",
                 "every fitted beta of eq. 3.4 above 0 by more than 2 sigma (S -> 0 as "
                 "(1 - e^2)^beta)",
                 all(f["exponent"] > 2 * f["exponent_err"] for f in betas))


def _check_low_density_order(table):
    slopes = []
    for ld in ASPECTS:
        for e in sorted({r["restitution"] for r in table.rows}):
            a = _points(table, "S", aspect=ld, area_fraction=0.1, restitution=e)
            b = _points(table, "S", aspect=ld, area_fraction=0.2, restitution=e)
            if a and b and a[0][1][0] > 0 and b[0][1][0] > 0:
                (sa, ea), (sb, eb) = a[0][1], b[0][1]
                slope = math.log(sb / sa) / math.log(2.0)
                slopes.append((slope, math.hypot(ea / sa, eb / sb) / math.log(2.0)))
    if not slopes:
        return None
    w = np.array([1 / e ** 2 for _, e in slopes])
    mean = float(np.sum(w * [s for s, _ in slopes]) / np.sum(w))
    err = float(1 / math.sqrt(np.sum(w)))
    return Check("3.1", "S increases as phi^2 at low area fractions",
                 f"d ln S / d ln phi between phi 0.1 and 0.2: {mean:.2f} ± {err:.2f} "
                 f"(weighted mean of {len(slopes)} (L/D, e); single ones "
                 f"{min(s for s, _ in slopes):.2f} ... {max(s for s, _ in slopes):.2f})",
                 "the mean slope within 1.5 ... 2.5", 1.5 <= mean <= 2.5)


def _fit_rows(fits, equation, **fixed):
    return [f for f in fits if f["equation"] == equation and f["points"] >= 3
            and all(f.get(k) is not None and math.isclose(f[k], v, abs_tol=1e-9)
                    for k, v in fixed.items())]


def _mean_exponent(rows):
    x = np.array([f["exponent"] for f in rows])
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 \
        else math.nan


def _check_exponent(fits, equation, name, paper_low, statement):
    low = _fit_rows(fits, equation, area_fraction=0.1)
    high = _fit_rows(fits, equation, area_fraction=0.7)
    if not low or not high:
        return None
    lo, hi = _mean_exponent(low), _mean_exponent(high)
    deviation = "E_LD" if equation == "3.2" else "E_en"
    devs = [f["deviation"] for f in fits if f["equation"] == equation and f["points"] >= 3]
    return Check("3.1", statement,
                 f"{name} at phi 0.1: {_pm(lo)}, at phi 0.7: {_pm(hi)} (mean of the "
                 f"fits over {'e' if equation == '3.2' else 'L/D'}); {deviation} "
                 f"{min(devs):.3f} ... {max(devs):.3f}",
                 f"{name}(0.1) within 0.15 of {paper_low}, {name}(0.7) below it",
                 abs(lo[0] - paper_low) <= 0.15 and hi[0] < lo[0])


def _check_scaled_temperature(table):
    pts = [p for phi in (0.1, 0.2, 0.3) for p in _points(table, "T_phi2_1me2",
                                                         area_fraction=phi)]
    if not pts:
        return None
    return Check("3.2", "T phi^2 (1 - e^2) is close to 0.1 and varies little with e "
                 "and L/D for area fractions up to about 0.3",
                 _range_text(pts, "T phi^2 (1 - e^2) at phi <= 0.3"),
                 "every value within 0.07 ... 0.13 (0.1 +- 30 %)",
                 _in_range(pts, 0.07, 0.13))


def _check_anisotropy(table):
    tx = _points(table, "Tx_over_T")
    ty = _points(table, "Ty_over_T")
    tw = _points(_dumbbells(table), "Tw_over_T")
    if not (tx and ty and tw):
        return None
    n_x = sum(v > 1 for _, (v, _) in tx)
    n_y = sum(v < 1 for _, (v, _) in ty)
    n_w = sum(v < 1 for _, (v, _) in tw)
    ok = all(v > 1 - 2 * e for _, (v, e) in tx) and all(v < 1 + 2 * e for _, (v, e) in ty) \
        and all(v < 1 + 2 * e for _, (v, e) in tw)
    return Check("3.2", "in all cases T_x > T, while T_y < T and T_omega < T",
                 f"T_x/T > 1 in {n_x} of {len(tx)} scenes, T_y/T < 1 in {n_y} of "
                 f"{len(ty)}, T_omega/T < 1 in {n_w} of {len(tw)} dumbbell scenes; "
                 f"{_range_text(tw, 'T_omega/T')}",
                 "each inequality holds within 2 sigma in every scene", ok)


def _check_equipartition(table):
    pts = []
    for row, tw in _points(_dumbbells(table), "Tw", area_fraction=0.7):
        tt = _value(row, "Tx"), _value(row, "Ty")
        trans = ((tt[0][0] + tt[1][0]) / 2, math.hypot(tt[0][1], tt[1][1]) / 2)
        pts.append((row, _ratio(tw, trans)))
    if not pts:
        return None
    return Check("4.1", "at high area fractions the energies of translation and "
                 "rotation differ by no more than 10 %",
                 _range_text(pts, "T_omega / ((T_x + T_y) / 2) at phi 0.7"),
                 "every ratio within 0.9 ... 1.1", _in_range(pts, 0.9, 1.1))


def _check_gaussian(table):
    skew = [p for k in ("skewness_vx", "skewness_vy", "skewness_w")
            for p in _points(table, k)]
    kurt = [p for k in ("kurtosis_vx", "kurtosis_vy", "kurtosis_w")
            for p in _points(table, k)]
    if not skew or not kurt:
        return None
    s = max(abs(v) for _, (v, _) in skew)
    k_lo, k_hi = _extreme(kurt, False), _extreme(kurt, True)
    return Check("3.3", "the velocity distributions (v_x, v_y, omega) are Gaussian to a "
                 "very good approximation: no skewness or flatness",
                 f"largest skewness in magnitude {s:.3f}; excess kurtosis from "
                 f"{_pm(k_lo[1])} ({_where(k_lo[0])}) to {_pm(k_hi[1])} "
                 f"({_where(k_hi[0])})",
                 "skewness and excess kurtosis within -0.2 ... 0.2 and -0.5 ... 0.5 "
                 "everywhere (a Gaussian has 0 and 0)",
                 s < 0.2 and max(abs(k_lo[1][0]), abs(k_hi[1][0])) < 0.5)


def _check_frequency_range(table):
    ratios = _ratios(table, "nu", {"area_fraction": 0.7}, {"area_fraction": 0.1})
    if not ratios:
        return None
    return Check("3.4", "the collision frequency grows by about two orders of magnitude "
                 "from phi 0.1 to 0.7",
                 _range_text(ratios, "nu(0.7) / nu(0.1)"),
                 "every ratio within 30 ... 300", _in_range(ratios, 30, 300))


def _check_frequency_aspect(table):
    ratios = _ratios(table, "nu", {"aspect": 1.0, "area_fraction": 0.7}, {"aspect": 0.0})
    if not ratios:
        return None
    return Check("4.2", "the collision frequency increases with L/D, by at most about a "
                 "factor 2 (L/D 1 against disks) at phi 0.7",
                 _range_text(ratios, "nu(L/D 1) / nu(disks) at phi 0.7"),
                 "every ratio within 1 ... 2.5", _in_range(ratios, 1.0, 2.5))


def _spread_over_restitution(table, key, restitutions):
    """Largest (max / min - 1) of ``key`` over ``restitutions`` at fixed (phi, L/D)."""
    worst = None
    for ld in (0.0,) + ASPECTS:
        for phi in sorted({r["area_fraction"] for r in table.rows}):
            pts = [p for p in _points(table, key, aspect=ld, area_fraction=phi)
                   if any(math.isclose(p[0]["restitution"], e) for e in restitutions)]
            if len(pts) >= 3:
                values = [v for _, (v, _) in pts]
                spread = max(values) / min(values) - 1
                if worst is None or spread > worst[1]:
                    worst = (pts[0][0], spread, len(pts))
    return worst


def _check_flat_in_restitution(table, key, name, section, statement, restitutions,
                               limit):
    worst = _spread_over_restitution(table, key, restitutions)
    if worst is None:
        return None
    row, spread, n = worst
    return Check(section, statement,
                 f"largest variation of {name} over e {', '.join(map(str, restitutions))}"
                 f" at fixed (phi, L/D): {100 * spread:.0f} % (phi "
                 f"{row['area_fraction']:g}, L/D {aspect_of(row):g}, {n} values)",
                 f"variation below {100 * limit:.0f} %", spread < limit)


def _check_range(table, key, name, section, statement, lo, hi, **fixed):
    pts = _points(table, key, **fixed)
    if not pts:
        return None
    return Check(section, statement, _range_text(pts, name),
                 f"every value within {lo:g} ... {hi:g} (widened by 2 sigma)",
                 _in_range(pts, lo, hi))


def _check_shear_ratio_elastic(table):
    pts = _points(table, "sxy_over_p", restitution=0.98)
    far = _points(table, "sxy_over_p", restitution=0.6)
    if not pts or not far:
        return None
    hi = _extreme(pts)
    lo_far = _extreme(far, False)
    return Check("3.4", "sigma_xy / p goes to zero as e -> 1 (as (1 - e^2)^(1/2))",
                 f"sigma_xy / p at e 0.98 at most {_pm(hi[1])} ({_where(hi[0])}); at "
                 f"e 0.6 at least {_pm(lo_far[1])}",
                 "every value at e 0.98 below every value at e 0.6",
                 hi[1][0] < lo_far[1][0])


def _check_normal_stress(table):
    low = _points(table, "N1_over_p", area_fraction=0.1)
    high = _points(table, "N1_over_p", aspect=1.0, area_fraction=0.7)
    if not low or not high:
        return None
    lo = _extreme(low, False)
    hi_max = _extreme(high)
    return Check("3.4", "the first normal stress difference (sigma_xx - sigma_yy) / p is "
                 "positive and large at low area fractions, small and negative for "
                 "larger L/D at high area fractions",
                 f"at phi 0.1 at least {_pm(lo[1])} ({_where(lo[0])}); at phi 0.7, "
                 f"L/D 1 at most {_pm(hi_max[1])}",
                 "positive at phi 0.1 everywhere, below 0.1 at phi 0.7 for L/D 1",
                 lo[1][0] > 0 and hi_max[1][0] < 0.1)


def _check_symmetric_stress(table):
    pts = _points(table, "antisymmetry")
    if not pts:
        return None
    z = np.array([v / e for _, (v, e) in pts if e > 0])
    largest = max(abs(v) for _, (v, _) in pts)
    within = float(np.mean(np.abs(z) < 2))
    return Check("3.4", "the stress tensor is symmetric: 2 (sigma_xy - sigma_yx) / "
                 "(sigma_xy + sigma_yx) within the 0.3 % of the statistics",
                 f"antisymmetry at most {largest:.2g} in magnitude; within 2 sigma of 0 in "
                 f"{100 * within:.0f} % of {len(z)} scenes (a normal gives 95 %)",
                 "at least 90 % of the scenes within 2 sigma of 0", within >= 0.9)


def _check_dissipation(table):
    d1 = [v for _, (v, _) in _points(table, "D_prime")]
    d2 = [v for _, (v, _) in _points(table, "D_double_prime")]
    if len(d1) < 3 or len(d2) < 3:
        return None
    cv1 = float(np.std(d1) / np.mean(d1))
    cv2 = float(np.std(d2) / np.mean(d2))
    return Check("3.5", "the dissipation scaled as D'' (by phi nu T) varies much less "
                 "with phi and e than scaled as D' (by phi^2 T^(3/2))",
                 f"relative spread over {len(d1)} scenes: D' {100 * cv1:.0f} %, D'' "
                 f"{100 * cv2:.0f} % (D'' from {min(d2):.3g} to {max(d2):.3g})",
                 "the spread of D'' below half that of D'", cv2 < 0.5 * cv1)


def _check_spin(table):
    low = _points(table, "omega_mean", aspect=1.0, area_fraction=0.1)
    high = _points(table, "omega_mean", aspect=1.0, area_fraction=0.7)
    near = [p for p in low if p[0]["restitution"] >= 0.9]
    if not near or not high:
        return None
    lo = [v for _, (v, _) in near]
    hi = [v for _, (v, _) in high]
    worst = max(near, key=lambda p: abs(p[1][0] + 0.5) / p[1][1] if p[1][1] > 0
                else math.inf)
    return Check("3.6", "the mean angular velocity is -0.5 (half the vorticity) at low "
                 "area fraction and e near 1, and smaller in magnitude (about half) at "
                 "area fractions above 0.4 (L/D 1)",
                 f"at phi 0.1, e >= 0.9: {min(lo):.3f} ... {max(lo):.3f} (furthest from "
                 f"-0.5: {_pm(worst[1])}, {_where(worst[0])}); at phi 0.7: "
                 f"{min(hi):.3f} ... {max(hi):.3f}",
                 "phi 0.1, e >= 0.9 within 2 sigma (or 0.05) of -0.5; omega at phi 0.7 "
                 "above -0.4 everywhere",
                 all(abs(v + 0.5) <= max(2 * e, 0.05) for _, (v, e) in near)
                 and all(v > -0.4 for v in hi))


def _check_temperature_aspect(table):
    ratios = _ratios(table, "T", {"aspect": 1.0}, {"aspect": 0.25})
    if not ratios:
        return None
    return Check("3.2, 4.1", "the granular temperature varies only slightly with L/D: "
                 "it depends on the area fraction and e",
                 _range_text(ratios, "T(L/D 1) / T(L/D 0.25)"),
                 "every ratio within 0.8 ... 1.25", _in_range(ratios, 0.8, 1.25))


def paper_checks(rows, fits):
    """The paper's statements checked against a study's table.

    Parameters
    ----------
    rows : list of dict
        The study's table (``StudyResults.rows``).
    fits : list of dict
        Its power-law fits (``figures.power_law_fits``).

    Returns
    -------
    list of Check
        One per statement whose scenes the study has (the others are left out).
    """
    table = Table(rows, None, lambda _: None)
    checks = [
        _check_max_order(table), _check_elastic_order(table, fits),
        _check_low_density_order(table),
        _check_exponent(fits, "3.2", "alpha", 1.0,
                        "S = A (L/D)^alpha (3.2): alpha is close to 1 at low area "
                        "fractions and decreases as the area fraction increases"),
        _check_exponent(fits, "3.4", "beta", 0.5,
                        "S = B (1 - e^2)^beta (3.4): beta is about 0.5 at low area "
                        "fractions and decreases as the area fraction increases; E_en "
                        "is small"),
        _check_scaled_temperature(table), _check_anisotropy(table),
        _check_equipartition(table), _check_temperature_aspect(table),
        _check_gaussian(table), _check_frequency_range(table),
        _check_frequency_aspect(table),
        _check_flat_in_restitution(table, "nu_over_phi_sqrtT", "nu / (phi T^(1/2))",
                                   "3.4", "nu / (phi T^(1/2)) varies very little with e",
                                   (0.98, 0.95, 0.9, 0.8, 0.7, 0.6), 0.2),
        _check_flat_in_restitution(table, "p_over_T", "p / T", "3.4",
                                   "p / T is nearly independent of e over e 0.99 ... 0.7",
                                   (0.98, 0.95, 0.9, 0.8, 0.7), 0.15),
        _check_range(table, "p_over_nu_sqrtT", "p / (nu T^(1/2))", "3.4",
                     "p / (nu T^(1/2)) varies in a narrow range, between about 0.1 "
                     "and 0.4", 0.1, 0.4),
        _check_shear_ratio_elastic(table),
        _check_range(table, "sxy_over_p_sqrt_1me2", "sigma_xy / (p (1 - e^2)^(1/2))",
                     "3.4", "sigma_xy / (p (1 - e^2)^(1/2)) varies from about 0.6 to 0.8 "
                     "for all area fractions and aspect ratios", 0.6, 0.8),
        _check_normal_stress(table), _check_symmetric_stress(table),
        _check_dissipation(table), _check_spin(table),
    ]
    return [c for c in checks if c is not None]


def seed_agreement(runs, names=("S", "T", "p", "nu")):
    """How the spread of the seeds agrees with their blocking errors.

    Parameters
    ----------
    runs : dict
        Scene name -> list of ``Results`` (``StudyResults.runs``); scenes with two or
        more runs count (their first two).
    names : tuple of str
        Results to compare.

    Returns
    -------
    dict
        name -> {"scenes": count, "rms_z": standard deviation of z = (x_1 - x_2) /
        sqrt(sigma_1^2 + sigma_2^2) across the scenes, "within_2": fraction with
        |z| < 2} (rms_z 1 and within_2 0.95 if the errors are right).
    """
    out = {}
    for name in names:
        z = []
        for results in runs.values():
            if len(results) < 2 or name not in results[0] or name not in results[1]:
                continue
            a, b = results[0][name], results[1][name]
            s = math.hypot(float(a.error), float(b.error))
            if s > 0 and math.isfinite(s):
                z.append((float(a.value) - float(b.value)) / s)
        if z:
            z = np.array(z)
            out[name] = {"scenes": len(z), "rms_z": float(np.sqrt(np.mean(z ** 2))),
                         "within_2": float(np.mean(np.abs(z) < 2))}
    return out


def write_checks(checks, agreement, path):
    """checks.md: the checks as a Markdown table, then the seeds' agreement."""
    verdict = {True: "agrees", False: "**differs**", None: "-"}
    lines = ["| section | the paper | granflow | criterion | verdict |",
             "| --- | --- | --- | --- | --- |"]
    lines += [f"| {c.section} | {c.paper} | {c.granflow} | {c.criterion} | "
              f"{verdict[c.agrees]} |" for c in checks]
    if agreement:
        lines += ["", "Seeds against blocking errors: z = (x_1 - x_2) / (sigma_1^2 + "
                  "sigma_2^2)^(1/2) over the scenes with two seeds (a unit normal if the "
                  "errors are right: rms 1, 95 % within 2).", "",
                  "| result | scenes | rms of z | within 2 |", "| --- | --- | --- | --- |"]
        lines += [f"| {name} | {a['scenes']} | {a['rms_z']:.2f} | "
                  f"{100 * a['within_2']:.0f} % |" for name, a in agreement.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def cost_figure(rows, path):
    """cost.png: CPU seconds of each scene (all its seeds) against the area fraction,
    one panel per L/D, one curve per e; and the total."""
    from matplotlib import colormaps   # after _matplotlib(), which says if it is missing

    aspects = sorted({aspect_of(r) for r in rows})
    fig = _matplotlib()(figsize=(3.4 * len(aspects), 3.6), layout="constrained")
    axes = fig.subplots(1, len(aspects), sharey=True, squeeze=False)
    restitutions = sorted({r["restitution"] for r in rows}, reverse=True)
    colours = colormaps["viridis"](np.linspace(0, 0.9, len(restitutions)))
    for ax, ld in zip(axes[0], aspects):
        for e, colour in zip(restitutions, colours):
            pts = sorted((r["area_fraction"], r["cpu_s"]) for r in rows
                         if aspect_of(r) == ld and r["restitution"] == e)
            if pts:
                ax.plot(*zip(*pts), "o-", color=colour, ms=4, label=f"$e_n$ = {e:g}")
        ax.set_yscale("log")
        ax.set_xlabel(r"area fraction $\phi$")
        ax.set_title("disks" if ld == 0 else f"L/D = {ld:g}")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("CPU seconds per scene (all seeds)")
    axes[0][-1].legend(fontsize=7)
    total = sum(r["cpu_s"] for r in rows)
    fig.suptitle(f"Where the CPU time goes: {len(rows)} scenes, {total / 3600:.2f} CPU "
                 "hours in all")
    fig.savefig(path, dpi=110)


def write_reproduction(results, out_dir, say=print):
    """checks.md (``paper_checks`` and ``seed_agreement``) and cost.png
    (``cost_figure``) of a study into ``out_dir`` (an existing folder; ``granflow
    study figures`` writes them beside the figures).

    Parameters
    ----------
    results : StudyResults
    out_dir : str
    say : callable
        Called with one line per file written.

    Returns
    -------
    list of str
        The paths written.
    """
    fits = power_law_fits(results.rows, say=lambda _: None)
    checks = paper_checks(results.rows, fits)
    agreement = seed_agreement(results.runs)
    path = os.path.join(out_dir, "checks.md")
    write_checks(checks, agreement, path)
    differ = sum(c.agrees is False for c in checks)
    say(f"wrote {path} ({len(checks)} statements of the paper checked, {differ} differ)")
    written = [path]
    if results.rows:
        path = os.path.join(out_dir, "cost.png")
        cost_figure(results.rows, path)
        say(f"wrote {path}: CPU seconds per scene")
        written.append(path)
    return written


__all__ = ["Check", "cost_figure", "paper_checks", "seed_agreement", "write_checks",
           "write_reproduction"]
