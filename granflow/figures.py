"""The paper's figures and fits from a study: figures 3-16 of Reddy, Talbot & Kumaran,
J. Fluid Mech. 2010 ("sheared inelastic dumbbells"), and the power laws of S.

``paper_figures(study, out_dir)`` writes into ``out_dir``

- ``fig03.png`` ... ``fig16.png``: one file per figure of the paper (panels (a), (b)
  side by side where the paper has them), with the caption's axes, scalings, symbols
  (one per parameter value: circle, triangle, ...) and line styles (one per L/D);
- ``fits.csv``: the fits of eq. 3.2, S = A (L/D)^alpha per (phi, e_n) over L/D in
  ``FIT_ASPECTS``, and of eq. 3.4, S = B (1 - e_n^2)^beta per (phi, L/D) over e_n in
  ``FIT_RESTITUTIONS`` (``granflow.observables.fits``, weighted by S_err), with the
  deviations E_LD (eq. 3.3) and E_en (eq. 3.5); columns in ``FIT_COLUMNS``;
- ``grid.csv``: the study's table (``StudyResults.to_csv``).

The scenes come from the study's table: disks (shape "disk", aspect None) are the
curves L/D = 0; a scene is found by (L/D, phi, e_n) whatever its N and shear rate (the
plotted quantities are scaled), the one with the most bodies where there are several.
Error bars are the table's ``_err`` columns (one standard error). A quantity that is not
a column of the table is computed from the columns it needs, its error propagated to
first order as if their errors were independent (``Quantity``). Units: D = m = 1, time
tau = 1 / shear rate, as everywhere in granflow; the plotted ratios are numbers.

A partial grid draws what it has: every curve of a caption that lacks scenes of the
paper's grid (``PAPER_AREA_FRACTIONS``, ``FIT_RESTITUTIONS``, ``FIT_ASPECTS``) is said
in one line, a figure with no data at all is not written (said), and a fit with fewer
than 2 points is skipped (said).
"""

import csv
import math
import os

import numpy as np

from .errors import ParameterError
from .observables.fits import fit_aspect, fit_restitution
from .plots import _matplotlib
from .study import StudyResults, load_study

#: the paper's area fractions along the phi axis (figures 4, 10, 12; fits 5b, 6b)
PAPER_AREA_FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
#: the aspect ratios of the fit of eq. 3.2 (and the sum of E_LD, eq. 3.3)
FIT_ASPECTS = (0.25, 0.5, 0.75, 1.0)
#: the restitutions of the fit of eq. 3.4 (and the sum of E_en, eq. 3.5)
FIT_RESTITUTIONS = (0.95, 0.9, 0.8, 0.7, 0.6)
#: the columns of fits.csv, in order (docs/studies.md)
FIT_COLUMNS = ("equation", "law", "area_fraction", "restitution", "aspect", "points",
               "x", "S", "S_err", "weighted", "prefactor", "prefactor_err", "exponent",
               "exponent_err", "deviation")
FIGURES = tuple(f"fig{k:02d}" for k in range(3, 17))
#: the caption's symbols
CIRCLE, TRIANGLE, DOWN, LEFT, RIGHT, DIAMOND, CROSS = "o", "^", "v", "<", ">", "D", "x"
SOLID, DASHED, DOTTED, BROKEN = "-", "--", ":", "-."
#: the area fractions of figures 7, 9, 11 and their symbols; figures 13, 15, 16 have
#: no 0.6; figure 14 draws 0.7 as a diamond
PHI_SYMBOLS = {0.1: CIRCLE, 0.3: DOWN, 0.5: RIGHT, 0.6: DIAMOND, 0.7: CROSS}
PHI_SYMBOLS_4 = {0.1: CIRCLE, 0.3: DOWN, 0.5: RIGHT, 0.7: CROSS}
LD_LINES = {1.0: SOLID, 0.25: DASHED, 0.0: DOTTED}      # figures 7a, 9, 10, 11
ONE_MINUS_E2 = r"$1 - e_n^2$"
PHI = r"area fraction $\phi$"


def _close(a, b):
    return a is not None and b is not None and math.isclose(a, b, abs_tol=1e-9)


def _g(x):
    return format(float(x), "g")


def aspect_of(row):
    """L/D of a row of the table: 0 for disks."""
    return 0.0 if row.get("shape") == "disk" or row.get("aspect") is None \
        else float(row["aspect"])


def _finite(x):
    return x is not None and isinstance(x, int | float) and math.isfinite(x)


class Quantity:
    """A plotted quantity of a row: the column ``key``, or, where the table has no
    such column, ``formula(values, phi, e, rate)`` of the columns ``inputs`` (a dict
    name -> value), its error by first-order propagation of the inputs' ``_err``
    (central differences, independent errors)."""

    def __init__(self, key, label, inputs=(), formula=None):
        self.key, self.label, self.inputs, self.formula = key, label, inputs, formula

    def __call__(self, row):
        """(value, error) of ``row``, or None where it cannot be had."""
        if _finite(row.get(self.key)):
            err = row.get(f"{self.key}_err")
            return float(row[self.key]), float(err) if _finite(err) else math.nan
        if self.formula is None or not all(_finite(row.get(k)) for k in self.inputs):
            return None
        args = (row["area_fraction"], row["restitution"], row["shear_rate"])
        values = {k: float(row[k]) for k in self.inputs}
        value = self.formula(values, *args)
        var = 0.0
        for k in self.inputs:
            h = max(abs(values[k]) * 1e-6, 1e-12)
            up, down = dict(values, **{k: values[k] + h}), dict(values, **{k: values[k] - h})
            slope = (self.formula(up, *args) - self.formula(down, *args)) / (2 * h)
            err = row.get(f"{k}_err")
            var += (slope * (float(err) if _finite(err) else math.nan)) ** 2
        return (value, math.sqrt(var)) if math.isfinite(value) else None


def _q(e):
    return 1.0 - e * e


QUANTITIES = {q.key: q for q in (
    Quantity("S", "order parameter $S$"),
    Quantity("T_phi2_1me2", r"$T\phi^2(1 - e_n^2)$", ("T",),
             lambda v, phi, e, g: v["T"] * phi ** 2 * _q(e)),
    Quantity("Tx_over_T", "$T_x/T$", ("Tx", "T"), lambda v, *_: v["Tx"] / v["T"]),
    Quantity("Ty_over_T", "$T_y/T$", ("Ty", "T"), lambda v, *_: v["Ty"] / v["T"]),
    Quantity("Tw_over_T", r"$T_\omega/T$", ("Tw", "T"), lambda v, *_: v["Tw"] / v["T"]),
    Quantity("nu", r"collision frequency $\nu$ (per body, per $\tau$)"),
    Quantity("nu_over_phi_sqrtT", r"$\nu/(\phi\sqrt{T})$", ("nu", "T"),
             lambda v, phi, e, g: v["nu"] / (phi * math.sqrt(v["T"]))),
    Quantity("p_over_T", "$p/T$", ("p", "T"), lambda v, *_: v["p"] / v["T"]),
    Quantity("p_over_nu_sqrtT", r"$p/(\nu\sqrt{T})$", ("p", "nu", "T"),
             lambda v, *_: v["p"] / (v["nu"] * math.sqrt(v["T"]))),
    Quantity("sxy_over_p", r"$\sigma_{xy}/p$", ("shear_stress", "p"),
             lambda v, *_: v["shear_stress"] / v["p"]),
    Quantity("sxy_over_p_sqrt_1me2", r"$\sigma_{xy}/(p\sqrt{1 - e_n^2})$",
             ("shear_stress", "p"),
             lambda v, phi, e, g: v["shear_stress"] / (v["p"] * math.sqrt(_q(e)))),
    Quantity("N1_over_p", r"$(\sigma_{xx} - \sigma_{yy})/p$", ("sxx", "syy", "p"),
             lambda v, *_: (v["sxx"] - v["syy"]) / v["p"]),
    Quantity("antisymmetry", r"$2(\sigma_{xy} - \sigma_{yx})/(\sigma_{xy} + \sigma_{yx})$",
             ("sxy", "syx"), lambda v, *_: 2 * (v["sxy"] - v["syx"]) / (v["sxy"] + v["syx"])),
    Quantity("D_prime", r"$D' = \sigma_{xy}\dot\gamma/((1 - e_n^2)\phi^2T^{3/2})$",
             ("shear_stress", "T"),
             lambda v, phi, e, g: v["shear_stress"] * g / (_q(e) * phi ** 2 * v["T"] ** 1.5)),
    Quantity("D_double_prime", r"$D'' = \sigma_{xy}\dot\gamma/((1 - e_n^2)\phi\nu T)$",
             ("shear_stress", "nu", "T"),
             lambda v, phi, e, g: v["shear_stress"] * g / (_q(e) * phi * v["nu"] * v["T"])),
    Quantity("omega_mean", r"mean angular velocity $\langle\omega\rangle$ "
                           r"(rad/$\tau$, ccw positive)"),
)}

#: the axes along which a curve runs: row -> x, label, the paper's values, their name
AXES = {
    "e": (lambda r: _q(r["restitution"]), ONE_MINUS_E2, FIT_RESTITUTIONS, "e"),
    "sqrt_e": (lambda r: math.sqrt(_q(r["restitution"])), r"$(1 - e_n^2)^{1/2}$",
               FIT_RESTITUTIONS, "e"),
    "phi": (lambda r: r["area_fraction"], PHI, PAPER_AREA_FRACTIONS, "phi"),
    "ld": (aspect_of, "aspect ratio $L/D$", FIT_ASPECTS, "L/D"),
}
PARAM = {"e": "restitution", "sqrt_e": "restitution", "phi": "area_fraction",
         "ld": "aspect"}


def _scene_text(fixed):
    """E.g. "L/D 1, phi 0.3" (in the order L/D, phi, e)."""
    names = {"aspect": "L/D", "area_fraction": "phi", "restitution": "e"}
    return ", ".join(f"{name} {_g(fixed[k])}" for k, name in names.items()
                     if fixed.get(k) is not None)


class Table:
    """The rows of a study (and its per-run Results, by scene name) as the figures
    read them, with the lines said about what is missing."""

    def __init__(self, rows, runs=None, say=print):
        self.rows, self.runs, self._say, self._said = list(rows), dict(runs or {}), say, set()

    def say(self, line):
        """Say ``line`` once (panels of several quantities lack the same scenes)."""
        if line not in self._said:
            self._said.add(line)
            self._say(line)

    def find(self, **fixed):
        """Rows with the scene keys ``fixed`` (aspect: L/D, 0 for disks), one per
        remaining scene keys' (L/D, phi, e): the one with the most bodies."""
        best = {}
        for row in self.rows:
            key = (aspect_of(row), row["area_fraction"], row["restitution"])
            have = dict(zip(("aspect", "area_fraction", "restitution"), key))
            if all(_close(have[k], v) for k, v in fixed.items()) \
                    and (key not in best or row["n"] > best[key]["n"]):
                best[key] = row
        return list(best.values())

    def curve(self, tag, axis, quantity, fixed):
        """(x, y, yerr) arrays of ``quantity`` along ``axis`` at ``fixed`` (sorted by
        x); says the paper's points of the curve it lacks."""
        x_of, _, paper, name = AXES[axis]
        points = []
        for row in self.find(**fixed):
            if axis in ("e", "sqrt_e") and not row["restitution"] < 1.0:
                continue
            value = quantity(row)
            if value is not None:
                points.append((x_of(row), *value, row[PARAM[axis]] if axis != "ld"
                               else aspect_of(row)))
        have = [p[3] for p in points]
        lacking = [v for v in paper if not any(_close(v, h) for h in have)]
        if lacking:
            what = "no scenes" if not points else "missing"
            self.say(f"{tag}: {_scene_text(fixed)}: {what} {name} "
                     f"{', '.join(_g(v) for v in lacking)}")
        points.sort()
        return tuple(np.array([p[k] for p in points], dtype=float) for k in range(3))


def _figure(panels, width=5.2, height=4.2):
    """A Figure of ``panels`` axes side by side (GranflowError without matplotlib)."""
    figure = _matplotlib()
    fig = figure(figsize=(width * panels, height), layout="constrained")
    axes = fig.subplots(1, panels, squeeze=False)[0]
    return fig, axes


def _legends(ax, symbols, lines):
    """Two legends: the symbols' parameter and the line styles' (label, style) pairs
    that were drawn."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=c, marker=m, linestyle="none", markerfacecolor=f,
                      label=label) for label, (m, c, f) in symbols.items()]
    styles = [Line2D([], [], color="0.3", linestyle=ls, label=label)
              for label, ls in lines.items()]
    if handles:
        first = ax.legend(handles=handles, fontsize=7, loc="best")
        if styles:
            ax.add_artist(first)
    if styles:
        ax.legend(handles=styles, fontsize=7, loc="lower right")


def _colour(k):
    return f"C{k % 10}"


def _panel(ax, table, tag, axis, quantity, symbol_param, symbols, line_param, lines,
           fixed=None, open_lines=(), log=False):
    """Curves of ``quantity`` along ``axis``: one per value of ``symbol_param``
    (``symbols``: value -> marker) and of ``line_param`` (``lines``: value -> line
    style; None for one line style; open symbols for the values in ``open_lines``), at
    ``fixed`` scene keys. Returns the number of points drawn."""
    names = {"area_fraction": r"$\phi$", "restitution": "$e_n$", "aspect": "$L/D$"}
    drawn, used_symbols, used_lines = 0, {}, {}
    for k, (sv, marker) in enumerate(symbols.items()):
        for lv, ls in (lines or {None: SOLID}).items():
            keys = dict(fixed or {}, **{symbol_param: sv})
            if line_param is not None:
                keys[line_param] = lv
            x, y, err = table.curve(tag, axis, quantity, keys)
            if not len(x):
                continue
            face = "none" if any(_close(lv, v) for v in open_lines) else _colour(k)
            ax.errorbar(x, y, yerr=np.nan_to_num(err), color=_colour(k), marker=marker,
                        markerfacecolor=face, linestyle=ls, markersize=5, capsize=2,
                        linewidth=1)
            drawn += len(x)
            used_symbols[f"{names[symbol_param]} = {_g(sv)}"] = (marker, _colour(k), face)
            if line_param is not None:
                fill = " (open)" if face == "none" else ""
                used_lines[f"{names[line_param]} = {_g(lv)}{fill}"] = ls
    ax.set_xlabel(AXES[axis][1])
    ax.set_ylabel(quantity.label)
    if log and drawn:
        ax.set_yscale("log")
    _legends(ax, used_symbols, used_lines)
    return drawn


def _title(fig, text):
    fig.suptitle(text, fontsize=10)


def _vs_restitution(number, quantities, titles, symbols=PHI_SYMBOLS, lines=LD_LINES,
                    log=(False, False)):
    """A figure of one or two panels of quantities against 1 - e_n^2, one curve per
    area fraction (``symbols``) and L/D (``lines``)."""
    def draw(table):
        fig, axes = _figure(len(quantities))
        drawn = 0
        for k, (ax, key) in enumerate(zip(axes, quantities)):
            tag = f"{number}({'ab'[k]})" if len(quantities) > 1 else number
            drawn += _panel(ax, table, tag, "e", QUANTITIES[key], "area_fraction",
                            symbols, "aspect", lines, log=log[k])
            ax.set_title(f"({'ab'[k]}) {titles[k]}" if len(quantities) > 1 else titles[k],
                         fontsize=9)
        return fig, drawn
    return draw


def fig03(table):
    """Figure 3: profiles across the channel, v_x* = v_x / (gamma l_y), phi* = phi /
    phi-bar, omega* = omega / omega-bar, sigma*_xx, sigma*_yy and sigma*_xy (the
    caption's sigma_zz: a 2D stress has no zz), each over its box average, against
    y* = y / l_y, for L/D 1, e_n 0.8, phi 0.1 (a) and 0.7 (b), from the run files
    (seeds combined: mean and standard error of the seeds' profiles; one seed: its own
    error). granflow's v_x is measured from the box centre, so the expected linear
    profile (dashed) is v_x* = y* - 1/2."""
    fig, axes = _figure(2)
    series = (("v_x", r"$v_x^* = v_x/(\dot\gamma l_y)$", CIRCLE),
              ("area_fraction", r"$\phi^* = \phi/\bar\phi$", TRIANGLE),
              ("omega", r"$\omega^* = \omega/\bar\omega$", DOWN),
              ("P_xx", r"$\sigma_{xx}^*$", LEFT), ("P_yy", r"$\sigma_{yy}^*$", RIGHT),
              ("shear_stress", r"$\sigma_{xy}^*$", DIAMOND))
    drawn = 0
    for ax, phi, part in zip(axes, (0.1, 0.7), "ab"):
        rows = table.find(aspect=1.0, area_fraction=phi, restitution=0.8)
        runs = [res for row in rows for res in table.runs.get(row["scene"], [])
                if res.profiles]
        ax.set_title(f"({part}) $\\phi$ = {_g(phi)}", fontsize=9)
        ax.set_xlabel(r"$y^* = y/l_y$")
        ax.set_ylabel("scaled profile")
        if not runs:
            table.say(f"fig03({part}): no run files of L/D 1, e 0.8, phi {_g(phi)}")
            continue
        y = np.asarray(runs[0].profiles["y"].value, dtype=float)
        ly = 2.0 * len(y) * y[0]
        rate = runs[0].scene.boundary.shear_rate
        for k, (key, label, marker) in enumerate(series):
            if key not in runs[0].profiles:
                continue
            value, err = _combined([(r.profiles[key].value, r.profiles[key].error)
                                    for r in runs])
            scale = rate * ly if key == "v_x" else float(np.mean(value))
            ax.errorbar(y / ly, value / scale, yerr=np.abs(err / scale), marker=marker,
                        color=_colour(k), linestyle="none", markersize=5, capsize=2,
                        label=label)
        ax.plot([0, 1], [-0.5, 0.5], "k--", linewidth=0.8,
                label=r"linear profile $v_x^* = y^* - 1/2$")
        ax.legend(fontsize=7)
        drawn += len(y)
    _title(fig, "Figure 3: profiles across the channel, L/D = 1, $e_n$ = 0.8 "
                "(each over its box average; error bars one standard error)")
    return fig, drawn


def _combined(pairs):
    """Mean of the seeds' arrays and its standard error (one seed: its own error)."""
    values = np.array([np.asarray(v, dtype=float) for v, _ in pairs])
    if len(values) == 1:
        return values[0], np.asarray(pairs[0][1], dtype=float)
    return values.mean(axis=0), values.std(axis=0, ddof=1) / math.sqrt(len(values))


def fig04(table):
    """Figure 4: S against phi for L/D 0.25 (dashed) and 1 (solid), e_n 0.7 (circle),
    0.8 (triangle), 0.9 (down), 0.95 (left), 0.98 (right)."""
    fig, axes = _figure(1)
    drawn = _panel(axes[0], table, "fig04", "phi", QUANTITIES["S"], "restitution",
                   {0.7: CIRCLE, 0.8: TRIANGLE, 0.9: DOWN, 0.95: LEFT, 0.98: RIGHT},
                   "aspect", {0.25: DASHED, 1.0: SOLID})
    _title(fig, "Figure 4: order parameter S against area fraction")
    return fig, drawn


RESTITUTION_SYMBOLS = {0.95: CIRCLE, 0.9: TRIANGLE, 0.8: DOWN, 0.7: LEFT, 0.6: RIGHT}
ASPECT_SYMBOLS = {0.25: CIRCLE, 0.5: LEFT, 0.75: DOWN, 1.0: DIAMOND}


def _fit_line(ax, fit, style, colour, sqrt_x=False):
    """The fitted power law over the range of its points (against sqrt(x) for eq. 3.4
    drawn against (1 - e_n^2)^(1/2))."""
    x = np.linspace(float(np.min(fit["fit"].x)), float(np.max(fit["fit"].x)), 50)
    ax.plot(np.sqrt(x) if sqrt_x else x, fit["fit"](x), color=colour, linestyle=style,
            linewidth=1)


def _fit_parameters(ax, fits, symbol_key, symbols, name, exponent, deviation):
    """Figure 5b / 6b: prefactor (open symbols), exponent (filled) and deviation + 1
    (symbol with a plus on top) against phi, one curve per value of ``symbol_key``."""
    from matplotlib.lines import Line2D

    drawn = 0
    for k, (value, marker) in enumerate(symbols.items()):
        mine = sorted((f for f in fits if _close(f[symbol_key], value)),
                      key=lambda f: f["area_fraction"])
        if not mine:
            continue
        phi = np.array([f["area_fraction"] for f in mine])
        c = _colour(k)
        for key, face in (("prefactor", "none"), ("exponent", c)):
            ax.errorbar(phi, [f[key] for f in mine],
                        yerr=np.nan_to_num([f[f"{key}_err"] for f in mine]), color=c,
                        marker=marker, markerfacecolor=face, linestyle=SOLID, capsize=2,
                        linewidth=1)
        dev = [f["deviation"] + 1.0 for f in mine]
        ax.plot(phi, dev, color=c, marker=marker, markerfacecolor="none",
                linestyle=DOTTED, linewidth=1)
        ax.plot(phi, dev, color=c, marker="+", markersize=11, linestyle="none")
        drawn += len(mine)
    symbol_name = "$e_n$" if symbol_key == "restitution" else "$L/D$"
    handles = [Line2D([], [], color=_colour(k), marker=m, linestyle="none",
                      label=f"{symbol_name} = {_g(v)}") for k, (v, m) in enumerate(symbols.items())
               if any(_close(f[symbol_key], v) for f in fits)]
    kinds = [Line2D([], [], color="0.3", marker="o", markerfacecolor="none",
                    linestyle=SOLID, label=f"{name} (open)"),
             Line2D([], [], color="0.3", marker="o", linestyle=SOLID,
                    label=f"{exponent} (filled)"),
             Line2D([], [], color="0.3", marker="+", markersize=9, linestyle=DOTTED,
                    label=f"{deviation} + 1")]
    if handles:
        ax.add_artist(ax.legend(handles=handles, fontsize=7, loc="upper left"))
    ax.legend(handles=kinds, fontsize=7, loc="lower right")
    ax.set_xlabel(PHI)
    ax.set_ylabel(f"{name}, {exponent}, {deviation} + 1")
    return drawn


def _points_and_fits(ax, table, tag, axis, fits, equation, symbol_key, symbols,
                     palette, lines):
    """Panel (a) of figures 5 and 6: S along ``axis`` as points, filled, one symbol per
    value of ``symbol_key`` (``symbols``: value -> marker; its colour that of the value
    in ``palette``, as in panel (b)), and the fits of ``equation`` through them as
    lines, one style per area fraction (``lines``). Returns the points drawn."""
    names = {"restitution": "$e_n$", "aspect": "$L/D$"}
    drawn, used, styles = 0, {}, {}
    for value, marker in symbols.items():
        c = _colour(list(palette).index(value))
        for phi, ls in lines.items():
            x, y, err = table.curve(tag, axis, QUANTITIES["S"],
                                    {"area_fraction": phi, symbol_key: value})
            if not len(x):
                continue
            ax.errorbar(x, y, yerr=np.nan_to_num(err), color=c, marker=marker,
                        linestyle="none", capsize=2)
            drawn += len(x)
            used[f"{names[symbol_key]} = {_g(value)}"] = (marker, c, c)
            for f in fits:
                if f["equation"] == equation and _close(f["area_fraction"], phi) \
                        and _close(f[symbol_key], value):
                    _fit_line(ax, f, ls, c, sqrt_x=axis == "sqrt_e")
                    styles[rf"$\phi$ = {_g(phi)} (fit)"] = ls
    _legends(ax, used, styles)
    ax.set_xlabel(AXES[axis][1])
    ax.set_ylabel(QUANTITIES["S"].label)
    return drawn


def fig05(table, fits):
    """Figure 5: (a) S against L/D for phi 0.3 (dotted), 0.5 (dashed), 0.7 (solid) at
    e_n 0.9 (triangle) and 0.7 (left), with the fits of eq. 3.2 S = A (L/D)^alpha; (b)
    A (open), alpha (filled) and E_LD + 1 (eq. 3.3; with a plus) against phi for e_n
    0.95 (circle), 0.9 (triangle), 0.8 (down), 0.7 (left), 0.6 (right)."""
    fig, axes = _figure(2)
    drawn = _points_and_fits(axes[0], table, "fig05(a)", "ld", fits, "3.2", "restitution",
                             {0.9: TRIANGLE, 0.7: LEFT}, RESTITUTION_SYMBOLS,
                             {0.3: DOTTED, 0.5: DASHED, 0.7: SOLID})
    axes[0].set_title(r"(a) S against L/D; lines: fits $S = A(L/D)^\alpha$ (3.2)",
                      fontsize=9)
    aspect_fits = [f for f in fits if f["equation"] == "3.2"]
    drawn += _fit_parameters(axes[1], aspect_fits, "restitution", RESTITUTION_SYMBOLS,
                             "A", r"$\alpha$", "$E_{LD}$")
    axes[1].set_title(r"(b) fit parameters of (3.2) and $E_{LD}$ (3.3)", fontsize=9)
    _title(fig, "Figure 5: the order parameter against the aspect ratio")
    return fig, drawn


def fig06(table, fits):
    """Figure 6: (a) S against (1 - e_n^2)^(1/2) for L/D 0.25 (circle) and 1 (diamond),
    filled, at phi 0.3 (solid), 0.5 (dashed), 0.7 (dotted), with the fits of eq. 3.4
    S = B (1 - e_n^2)^beta; (b) B (open), beta (filled) and E_en + 1 (eq. 3.5; with a
    plus) against phi for L/D 0.25 (circle), 0.5 (left), 0.75 (down), 1 (diamond)."""
    fig, axes = _figure(2)
    drawn = _points_and_fits(axes[0], table, "fig06(a)", "sqrt_e", fits, "3.4", "aspect",
                             {0.25: CIRCLE, 1.0: DIAMOND}, ASPECT_SYMBOLS,
                             {0.3: SOLID, 0.5: DASHED, 0.7: DOTTED})
    axes[0].set_title(r"(a) S against $(1-e_n^2)^{1/2}$; lines: fits "
                      r"$S = B(1-e_n^2)^\beta$ (3.4)", fontsize=9)
    drawn += _fit_parameters(axes[1], [f for f in fits if f["equation"] == "3.4"],
                             "aspect", ASPECT_SYMBOLS, "B", r"$\beta$", "$E_{en}$")
    axes[1].set_title(r"(b) fit parameters of (3.4) and $E_{en}$ (3.5)", fontsize=9)
    _title(fig, "Figure 6: the order parameter against the inelasticity")
    return fig, drawn


def fig07(table):
    """Figure 7: (a) T phi^2 (1 - e_n^2) against 1 - e_n^2 for phi 0.1 (circle), 0.3
    (down), 0.5 (right), 0.6 (diamond), 0.7 (cross), L/D 1 (solid), 0.25 (dashed), 0
    (dotted); (b) T_x/T (solid), T_y/T (broken), T_omega/T (dotted) for L/D 1."""
    fig, axes = _figure(2)
    drawn = _panel(axes[0], table, "fig07(a)", "e", QUANTITIES["T_phi2_1me2"],
                   "area_fraction", PHI_SYMBOLS, "aspect", LD_LINES)
    axes[0].set_title("(a) scaled temperature", fontsize=9)
    ax = axes[1]
    used = {}
    for key, ls in (("Tx_over_T", SOLID), ("Ty_over_T", DASHED), ("Tw_over_T", DOTTED)):
        for k, (phi, marker) in enumerate(PHI_SYMBOLS.items()):
            x, y, err = table.curve("fig07(b)", "e", QUANTITIES[key],
                                    {"aspect": 1.0, "area_fraction": phi})
            if len(x):
                ax.errorbar(x, y, yerr=np.nan_to_num(err), color=_colour(k), marker=marker,
                            linestyle=ls, markersize=5, capsize=2, linewidth=1)
                drawn += len(x)
                used[rf"$\phi$ = {_g(phi)}"] = (marker, _colour(k), _colour(k))
    _legends(ax, used, {"$T_x/T$": SOLID, "$T_y/T$": DASHED, r"$T_\omega/T$": DOTTED})
    ax.set_xlabel(ONE_MINUS_E2)
    ax.set_ylabel(r"$T_x/T$, $T_y/T$, $T_\omega/T$")
    ax.set_title("(b) temperature anisotropy, L/D = 1", fontsize=9)
    _title(fig, "Figure 7: granular temperature against the inelasticity")
    return fig, drawn


def fig08(table):
    """Figure 8: velocity distributions f(v'_x/sqrt(T_x)) (circle), f(v'_y/sqrt(T_y))
    (triangle), f(omega'/sqrt(T_omega)) (down) for L/D 1, e_n 0.95 (open) and 0.7
    (filled), phi 0.1 (a) and 0.7 (b), the seeds' histograms combined (mean and
    standard error); dashed: the Gaussian exp(-u^2/2) / sqrt(2 pi); log scale."""
    fig, axes = _figure(2)
    drawn = 0
    comps = (("f_x", r"$f(v'_x/\sqrt{T_x})$", CIRCLE), ("f_y", r"$f(v'_y/\sqrt{T_y})$",
                                                        TRIANGLE),
             ("f_w", r"$f(\omega'/\sqrt{T_\omega})$", DOWN))
    for ax, phi, part in zip(axes, (0.1, 0.7), "ab"):
        ax.set_title(f"({part}) $\\phi$ = {_g(phi)}", fontsize=9)
        ax.set_xlabel(r"$v'_x/\sqrt{T_x}$, $v'_y/\sqrt{T_y}$, $\omega'/\sqrt{T_\omega}$")
        ax.set_ylabel("probability density $f$")
        here = 0
        for e, filled in ((0.95, False), (0.7, True)):
            rows = table.find(aspect=1.0, area_fraction=phi, restitution=e)
            hists = [res.histograms["velocity_distribution"] for row in rows
                     for res in table.runs.get(row["scene"], [])
                     if "velocity_distribution" in res.histograms]
            if not hists:
                table.say(f"fig08({part}): no run files of L/D 1, e {_g(e)}, phi {_g(phi)}")
                continue
            for k, (key, label, marker) in enumerate(comps):
                if key not in hists[0]:
                    continue
                value, err = _combined([(h[key].density, h[key].error) for h in hists])
                keep = value > 0
                # on the log scale a lower bar reaches at most 90 % of the way to 0
                low = np.minimum(err[keep], 0.9 * value[keep])
                ax.errorbar(hists[0][key].centres[keep], value[keep],
                            yerr=[low, err[keep]],
                            color=_colour(k), marker=marker, linestyle="none",
                            markerfacecolor=_colour(k) if filled else "none",
                            markersize=4, capsize=1.5, label=f"{label}, $e_n$ = {_g(e)}")
                here += int(keep.sum())
        if here:
            u = np.linspace(-5, 5, 201)
            ax.plot(u, np.exp(-0.5 * u * u) / math.sqrt(2 * math.pi), "k--", linewidth=1,
                    label="Gaussian")
            ax.set_yscale("log")
            ax.legend(fontsize=6)
        drawn += here
    _title(fig, "Figure 8: velocity distributions, L/D = 1 (open: $e_n$ = 0.95, filled: "
                "$e_n$ = 0.7)")
    return fig, drawn


def fig10(table):
    """Figure 10: nu / (phi sqrt T) against phi for L/D 1 (solid), 0.25 (dashed), 0
    (dotted), e_n 0.9 (circle) and 0.7 (triangle); log scale."""
    fig, axes = _figure(1)
    drawn = _panel(axes[0], table, "fig10", "phi", QUANTITIES["nu_over_phi_sqrtT"],
                   "restitution", {0.9: CIRCLE, 0.7: TRIANGLE}, "aspect", LD_LINES,
                   log=True)
    _title(fig, "Figure 10: scaled collision frequency against area fraction")
    return fig, drawn


def _mean_over_restitution(rows):
    """(value, error) of p/T averaged over the rows' restitutions (the paper's
    e-averaged equation of state): the plain mean, error sqrt(sum err^2) / k."""
    values = [v for v in (QUANTITIES["p_over_T"](r) for r in rows) if v is not None]
    if not values:
        return None
    k = len(values)
    return (sum(v for v, _ in values) / k, math.sqrt(sum(e * e for _, e in values)) / k)


def fig12(table):
    """Figure 12: p/T averaged over the restitutions of each (L/D, phi), against phi,
    for L/D 1 (circle), 0.75 (triangle), 0.5 (down), 0.25 (diamond), 0 (cross); log
    scale."""
    fig, axes = _figure(1)
    ax = axes[0]
    drawn, used = 0, {}
    for k, (ld, marker) in enumerate({1.0: CIRCLE, 0.75: TRIANGLE, 0.5: DOWN,
                                      0.25: DIAMOND, 0.0: CROSS}.items()):
        points = []
        for phi in sorted({r["area_fraction"] for r in table.find(aspect=ld)}):
            mean = _mean_over_restitution(table.find(aspect=ld, area_fraction=phi))
            if mean is not None:
                points.append((phi, *mean))
        lacking = [p for p in PAPER_AREA_FRACTIONS
                   if not any(_close(p, q[0]) for q in points)]
        if lacking:
            table.say(f"fig12: L/D {_g(ld)}: {'missing' if points else 'no scenes'} phi "
                      f"{', '.join(_g(v) for v in lacking)}")
        if points:
            x, y, err = (np.array(c) for c in zip(*points))
            ax.errorbar(x, y, yerr=np.nan_to_num(err), color=_colour(k), marker=marker,
                        linestyle=SOLID, capsize=2, linewidth=1)
            used[f"$L/D$ = {_g(ld)}"] = (marker, _colour(k), _colour(k))
            drawn += len(x)
    if drawn:
        ax.set_yscale("log")
    _legends(ax, used, {})
    ax.set_xlabel(PHI)
    ax.set_ylabel(r"$p/T$, averaged over $e_n$")
    _title(fig, "Figure 12: the equation of state p/T against area fraction")
    return fig, drawn


def fig14(table):
    """Figure 14: (a) (sigma_xx - sigma_yy)/p and (b) 2 (sigma_xy - sigma_yx) /
    (sigma_xy + sigma_yx) against 1 - e_n^2 for L/D 1 (filled) and 0.25 (open), phi 0.1
    (circle), 0.3 (down), 0.5 (right), 0.7 (diamond)."""
    fig, axes = _figure(2)
    symbols = {0.1: CIRCLE, 0.3: DOWN, 0.5: RIGHT, 0.7: DIAMOND}
    drawn = 0
    for ax, key, part, text in ((axes[0], "N1_over_p", "a", "first normal stress difference"),
                                (axes[1], "antisymmetry", "b", "stress antisymmetry")):
        drawn += _panel(ax, table, f"fig14({part})", "e", QUANTITIES[key],
                        "area_fraction", symbols, "aspect", {1.0: SOLID, 0.25: DASHED},
                        open_lines=(0.25,))
        ax.set_title(f"({part}) {text}; filled: L/D = 1, open: L/D = 0.25", fontsize=9)
    _title(fig, "Figure 14: normal stress difference and stress antisymmetry")
    return fig, drawn


def fig16(table):
    """Figure 16: <omega> against 1 - e_n^2 for L/D 1, phi 0.1 (circle), 0.3 (down),
    0.5 (right), 0.7 (cross); error bars one standard error (the paper's are twice the
    spread across the channel); dashed: -gamma/2, half the vorticity."""
    fig, axes = _figure(1)
    drawn = _panel(axes[0], table, "fig16", "e", QUANTITIES["omega_mean"],
                   "area_fraction", PHI_SYMBOLS_4, None, None, fixed={"aspect": 1.0})
    if drawn:
        axes[0].axhline(-0.5, color="k", linestyle="--", linewidth=0.8)
        axes[0].text(0.02, -0.5, r" $-\dot\gamma/2$", va="bottom",
                     transform=axes[0].get_yaxis_transform(), fontsize=8)
    _title(fig, "Figure 16: mean angular velocity, L/D = 1 (shear rate 1)")
    return fig, drawn


#: figure name -> (draw(table) or draw(table, fits), one line of what it shows)
DRAW = {
    "fig03": (fig03, "profiles across the channel"),
    "fig04": (fig04, "S against phi"),
    "fig05": (fig05, "S against L/D, fits of eq. 3.2"),
    "fig06": (fig06, "S against (1 - e^2)^1/2, fits of eq. 3.4"),
    "fig07": (fig07, "scaled temperature and its anisotropy"),
    "fig08": (fig08, "velocity distributions"),
    "fig09": (_vs_restitution("fig09", ("nu", "nu_over_phi_sqrtT"),
                              ("collision frequency", "scaled collision frequency"),
                              log=(True, False)), "collision frequency"),
    "fig10": (fig10, "nu / (phi sqrt T) against phi"),
    "fig11": (_vs_restitution("fig11", ("p_over_T", "p_over_nu_sqrtT"),
                              ("pressure over temperature",
                               r"pressure over $\nu\sqrt{T}$"), log=(True, False)),
              "p / T and p / (nu sqrt T)"),
    "fig12": (fig12, "equation of state p / T against phi"),
    "fig13": (_vs_restitution("fig13", ("sxy_over_p", "sxy_over_p_sqrt_1me2"),
                              ("shear stress over pressure",
                               (r"scaled by $\sqrt{1-e_n^2}$ (the text; the caption "
                                r"writes $1-e_n^2$)")),
                              symbols=PHI_SYMBOLS_4,
                              lines={0.0: SOLID, 0.25: DASHED, 1.0: DOTTED}),
              "shear stress over pressure"),
    "fig14": (fig14, "normal stress difference and antisymmetry"),
    "fig15": (_vs_restitution("fig15", ("D_prime", "D_double_prime"),
                              ("scaled dissipation rate $D'$",
                               "scaled dissipation rate $D''$"), symbols=PHI_SYMBOLS_4,
                              lines={0.0: DASHED, 0.25: BROKEN, 1.0: SOLID}),
              "scaled dissipation rates D' and D''"),
    "fig16": (fig16, "mean angular velocity"),
}
TITLES = {
    "fig09": "Figure 9: collision frequency against the inelasticity",
    "fig11": "Figure 11: pressure over temperature against the inelasticity",
    "fig13": "Figure 13: shear stress over pressure against the inelasticity",
    "fig15": "Figure 15: scaled dissipation rates against the inelasticity",
}


# -- fits ------------------------------------------------------------------------------
def power_law_fits(rows, say=print):
    """The fits of eqs. 3.2 and 3.4 to the rows' S (module docstring), one dict per fit
    with the keys ``FIT_COLUMNS`` (docs/studies.md) and ``fit``, the ``PowerLawFit``.

    Parameters
    ----------
    rows : list of dict
        Rows of a study's table (``StudyResults.rows``): scene keys, ``S``, ``S_err``.
    say : callable
        Called with one line for each fit skipped (fewer than 2 points, or the fit
        failed) and each fit done unweighted (an S_err not positive and finite).

    Returns
    -------
    list of dict
        Eq. 3.2 fits first (by e, then phi), then eq. 3.4 fits (by L/D, then phi).
    """
    table = Table([r for r in rows if r.get("shape") != "disk" and _finite(r.get("S"))],
                  say=say)
    fits = []
    for e in sorted({r["restitution"] for r in table.rows}, reverse=True):
        for phi in sorted({r["area_fraction"] for r in table.rows}):
            points = sorted((aspect_of(r), r) for r in table.find(area_fraction=phi,
                                                                 restitution=e)
                            if any(_close(aspect_of(r), a) for a in FIT_ASPECTS))
            fits += _fit(points, "3.2", {"area_fraction": phi, "restitution": e,
                                         "aspect": None}, fit_aspect, say)
    for ld in sorted({aspect_of(r) for r in table.rows}):
        for phi in sorted({r["area_fraction"] for r in table.rows}):
            points = sorted((r["restitution"], r) for r in table.find(area_fraction=phi,
                                                                     aspect=ld)
                            if any(_close(r["restitution"], e) for e in FIT_RESTITUTIONS))
            fits += _fit(points, "3.4", {"area_fraction": phi, "restitution": None,
                                         "aspect": ld}, fit_restitution, say)
    return fits


def _fit(points, equation, keys, fitter, say):
    """[the fits.csv row of one fit] or [] (said) for fewer than 2 points."""
    law = "S = A (L/D)^alpha" if equation == "3.2" else "S = B (1 - e^2)^beta"
    what = _scene_text(keys)
    if not points:
        return []
    if len(points) < 2:
        say(f"fits: eq. {equation} at {what} skipped: 1 point "
            f"({'L/D' if equation == '3.2' else 'e'} {_g(points[0][0])})")
        return []
    x = [p for p, _ in points]
    s = [float(r["S"]) for _, r in points]
    err = [r.get("S_err") for _, r in points]
    weighted = all(_finite(v) and v > 0 for v in err)
    if not weighted:
        say(f"fits: eq. {equation} at {what}: unweighted (an S_err is not positive)")
    try:
        fit = fitter(x, s, [float(v) for v in err] if weighted else None)
    except (RuntimeError, ValueError) as exc:
        say(f"fits: eq. {equation} at {what} skipped: the fit failed ({exc})")
        return []
    return [{"equation": equation, "law": law, **keys, "points": len(points),
             "x": " ".join(_g(v) for v in x), "S": " ".join(f"{v:.6g}" for v in s),
             "S_err": " ".join(f"{float(v):.3g}" for v in err), "weighted": weighted,
             "prefactor": fit.prefactor, "prefactor_err": fit.prefactor_error,
             "exponent": fit.exponent, "exponent_err": fit.exponent_error,
             "deviation": fit.deviation, "fit": fit}]


def write_fits(fits, path):
    """fits.csv: one row per fit, the columns ``FIT_COLUMNS`` (empty: not given)."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIT_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for fit in fits:
            writer.writerow({k: "" if fit[k] is None else fit[k] for k in FIT_COLUMNS})


# -- the whole set -----------------------------------------------------------------------
def _out_dir(out_dir):
    """``out_dir``, made if missing (ParameterError naming the problem otherwise)."""
    out_dir = os.fspath(out_dir)
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise ParameterError(f"cannot write figures into {out_dir}: it is a file; give "
                             "-o a folder")
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"cannot make the folder {out_dir} ({exc.strerror or exc}); "
                             "give -o a folder that can be written") from None
    if not os.access(out_dir, os.W_OK):
        raise ParameterError(f"cannot write into {out_dir}: the folder is not writable; "
                             "give -o another folder")
    return out_dir


def paper_figures(study, out_dir, say=print):
    """Write the paper's figures 3-16, fits.csv and grid.csv of a study into ``out_dir``.

    Parameters
    ----------
    study : str, os.PathLike or StudyResults
        A study's folder (``granflow study run --out``) or its loaded results.
    out_dir : str or os.PathLike
        Folder of the outputs (made if missing).
    say : callable
        Called with one line per file written, per figure not written (no data) and
        per curve or fit that lacks scenes (module docstring).

    Returns
    -------
    list of str
        The paths written: grid.csv, fits.csv, then the figures that had data.

    Raises
    ------
    ParameterError
        If ``study`` is not a study folder or ``out_dir`` cannot be written.
    """
    results = study if isinstance(study, StudyResults) else load_study(study)
    out_dir = _out_dir(out_dir)
    written = []
    grid = os.path.join(out_dir, "grid.csv")
    results.to_csv(grid)
    written.append(grid)
    say(f"wrote {grid} (the study's table: {len(results.rows)} scenes)")
    fits = power_law_fits(results.rows, say)
    path = os.path.join(out_dir, "fits.csv")
    write_fits(fits, path)
    written.append(path)
    say(f"wrote {path} ({len(fits)} power-law fits of S)")
    table = Table(results.rows, results.runs, say)
    for name in FIGURES:
        draw, what = DRAW[name]
        fig, drawn = draw(table, fits) if name in ("fig05", "fig06") else draw(table)
        if name in TITLES:
            _title(fig, TITLES[name])
        if not drawn:
            say(f"{name}.png not written: the study has no scenes of figure "
                f"{int(name[3:])} ({what})")
            continue
        path = os.path.join(out_dir, f"{name}.png")
        fig.savefig(path, dpi=120)
        written.append(path)
        say(f"wrote {path}: {what} ({drawn} point{'s' * (drawn != 1)})")
    return written


__all__ = ["FIGURES", "FIT_COLUMNS", "QUANTITIES", "Quantity", "Table", "aspect_of",
           "paper_figures", "power_law_fits", "write_fits"]
