"""Figures of a run file (matplotlib, the optional ``plot`` extra).

``snapshot``: the bodies of the last checkpoint drawn to scale (every disk of every
body), with the parts of their periodic / Lees-Edwards images that fall inside the
box, coloured by orientation (angle mod 180 degrees) for shapes that rotate, as
figure 2 of the paper.

``profiles``: figure 3 of the paper, one panel per quantity across the channel
(y / l_y, the slabs of ``Profiles``): area fraction; v_x with the imposed shear
profile shear_rate (y - l_y / 2); omega (bodies that rotate) with the fluid's
-shear_rate / 2; the temperatures T_x, T_y, T_w and T; the normal stresses P_xx, P_yy
(pressure-tensor components, positive in compression) and p; the shear stress
-(P_xy + P_yx) / 2. Dashed: the box average over the slabs. Error bars: one standard
error.

Both figures name the scene (``config.describe``: shape, N, area fraction, e,
boundary) and the strain in their title. Units on the axes: D the disk diameter, m
the body mass, tau = 1 / shear rate (the run's time unit without shear); stresses are
2D (force per length), m / tau^2. Each function returns the matplotlib Figure (no
pyplot state is kept) and writes it to ``out`` if given.
"""

import itertools
import math
import os

import numpy as np

from .config import describe
from .errors import GranflowError
from .io import load
from .io.read import stored_state
from .observables.kinematics import area_fraction

TEMPERATURE = "m D$^2$/$\\tau^2$"
STRESS = "m/$\\tau^2$"


def _matplotlib():
    try:
        import matplotlib
    except ImportError:
        raise GranflowError("plots need matplotlib: pip install 'granflow[plot]'") from None
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    return Figure


def formats():
    """The image formats (file suffixes) matplotlib can write here."""
    figure = _matplotlib()
    return sorted(figure().canvas.get_supported_filetypes())


def check_output(out):
    """GranflowError unless the suffix of ``out`` is an image format matplotlib writes."""
    suffix = os.path.splitext(out)[1].lstrip(".").lower()
    known = formats()
    if suffix not in known:
        what = f"format {suffix!r}" if suffix else "no suffix"
        raise GranflowError(f"cannot write {out}: {what} is not an image format "
                            f"matplotlib writes; use one of {', '.join(known)}")


def _save(fig, out):
    if out is not None:
        try:
            fig.savefig(out, dpi=150, bbox_inches="tight")
        except OSError as exc:
            raise GranflowError(f"cannot write {out}: {exc.strerror or exc}") from None
    return fig


def _scene_title(scene, state):
    return describe(scene, state.n, area_fraction(scene, state))


def _clock(scene):
    """("strain" or "time", factor from time to it)."""
    rate = scene.boundary.shear_rate
    return ("strain", abs(rate)) if rate != 0.0 else ("time", 1.0)


def snapshot(path, out=None):
    """The stored state of the run file ``path``, drawn to scale (a Figure)."""
    figure = _matplotlib()
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Rectangle

    scene, state = stored_state(path)
    info = load(path).info
    lx, ly = (float(v) for v in state.box)
    offsets, diameters = scene.shape.disks()
    c, s = np.cos(state.angles), np.sin(state.angles)
    centres = [state.positions + np.column_stack([c * ox - s * oy, s * ox + c * oy])
               for ox, oy in offsets]
    degrees = np.degrees(np.mod(state.angles, math.pi))
    reach = float(np.max(diameters))
    sheared = scene.boundary.shear_rate != 0.0
    patches, values = [], []
    for ky in (-1, 0, 1):
        shift_x = ky * state.shear_offset if sheared else 0.0
        for kx in (-1, 0, 1):
            dx, dy = kx * lx + shift_x, ky * ly
            for xy, d in zip(centres, diameters):
                x, y = xy[:, 0] + dx, xy[:, 1] + dy
                inside = ((x > -reach) & (x < lx + reach) & (y > -reach)
                          & (y < ly + reach))
                for k in np.flatnonzero(inside):
                    patches.append(Circle((x[k], y[k]), 0.5 * d))
                    values.append(degrees[k])
    fig = figure(figsize=(6.4, 6.4 * ly / lx + 0.6))
    ax = fig.add_subplot()
    rotating = type(scene.shape).rotating
    if rotating:
        coll = PatchCollection(patches, cmap="twilight", edgecolor="k", linewidth=0.3)
        coll.set_array(np.array(values))
        coll.set_clim(0.0, 180.0)
    else:
        coll = PatchCollection(patches, facecolor="#9ecae1", edgecolor="k", linewidth=0.3)
    ax.add_collection(coll)
    coll.set_clip_path(Rectangle((0, 0), lx, ly, transform=ax.transData))
    ax.add_patch(Rectangle((0, 0), lx, ly, fill=False, edgecolor="k", linewidth=1.0))
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    ax.set_xlabel("x (D)")
    ax.set_ylabel("y (D)")
    word, factor = _clock(scene)
    ax.set_title(f"{_scene_title(scene, state)}\nat {word} {state.time * factor:.4g} "
                 f"(equilibration {info.get('equilibrate_strain', 0):.4g}, measured "
                 f"{info.get('strain', 0):.4g})", fontsize=9)
    if rotating:
        bar = fig.colorbar(coll, ax=ax, fraction=0.046, ticks=[0, 45, 90, 135, 180])
        bar.set_label("orientation: angle of the body axis to x, mod 180 (degrees)")
    return _save(fig, out)


def profiles(path, out=None):
    """The profiles of the run file ``path`` across the channel (figure 3), one panel
    per quantity (a Figure)."""
    figure = _matplotlib()
    results = load(path)
    prof = results.profiles
    if not prof:
        raise GranflowError(f"{path} holds no profiles yet (no sample was taken, or the "
                            "run measured no Profiles observable)")
    scene, state = stored_state(path)
    ly = float(state.box[1])
    gamma = scene.boundary.shear_rate
    y = np.asarray(prof["y"].value) / ly
    markers = itertools.cycle("os^Dv")

    def series(ax, key, label=None):
        est = prof[key]
        value = np.asarray(est.value, dtype=float)
        ax.errorbar(y, value, yerr=np.asarray(est.error, dtype=float), marker=next(markers),
                    markersize=4, linestyle="none", capsize=2, label=label)
        return value

    def average(ax, value, label="box average"):
        ax.axhline(float(np.mean(value)), color="0.4", linestyle="--", linewidth=0.8,
                   label=label)

    def line(ax, values, label):
        ax.plot([0, 1], values, "k:", linewidth=1.0, label=label)

    panels = []

    def area_fraction(ax):
        average(ax, series(ax, "area_fraction"))
        ax.set_ylabel(r"area fraction $\phi$ (dimensionless)")
    panels.append(area_fraction)

    def velocity(ax):
        series(ax, "v_x")
        line(ax, [-0.5 * gamma * ly, 0.5 * gamma * ly],
             r"imposed $\dot\gamma\,(y - l_y/2)$")
        ax.set_ylabel(r"$v_x$ (D/$\tau$)")
    panels.append(velocity)

    if "omega" in prof:
        def spin(ax):
            average(ax, series(ax, "omega"))
            if gamma:
                line(ax, [-0.5 * gamma] * 2, r"fluid $-\dot\gamma/2$")
            ax.set_ylabel(r"angular velocity $\omega$ (rad/$\tau$)")
        panels.append(spin)

    def curves(items, ylabel):
        """A panel of the profiles ``items`` (key, label) that the run has."""
        def panel(ax):
            for key, label in items:
                if key in prof:
                    series(ax, key, label)
            ax.set_ylabel(ylabel)
        return panel

    panels.append(curves((("T_x", "$T_x$"), ("T_y", "$T_y$"), ("T_w", r"$T_\omega$"),
                          ("T", "$T$")), f"temperature ({TEMPERATURE})"))
    panels.append(curves((("P_xx", r"$\sigma_{xx}$"), ("P_yy", r"$\sigma_{yy}$"),
                          ("p", "$p$")), f"normal stress ({STRESS})"))

    def shear_stress(ax):
        average(ax, series(ax, "shear_stress"))
        ax.set_ylabel(rf"shear stress $\sigma_{{xy}}$ ({STRESS})")
    panels.append(shear_stress)

    fig = figure(figsize=(11, 6.6), layout="constrained")
    axes = fig.subplots(2, 3).ravel()
    for ax, draw in zip(axes, panels):
        draw(ax)
        ax.set_xlim(0, 1)
        ax.set_xlabel(f"$y / l_y$  ($l_y$ = {ly:.4g} D)")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    for ax in axes[len(panels):]:
        ax.remove()
    word, _ = _clock(scene)
    fig.suptitle(f"{_scene_title(scene, state)}\nprofiles in {len(y)} slabs across y, "
                 f"measured over {word} {results.info.get('strain', 0):g}; error bars one "
                 "standard error", fontsize=10)
    return _save(fig, out)
