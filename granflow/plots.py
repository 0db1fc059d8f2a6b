"""Figures of a run file (matplotlib, the optional ``plot`` extra).

``snapshot``: the bodies of the last checkpoint drawn to scale (every disk of every
body), with the parts of their periodic / Lees-Edwards images that fall inside the
box, coloured by orientation (angle mod pi), as figure 2 of the paper.

``profiles``: figure 3 of the paper - across the channel, y* = y / l_y in the slabs of
``Profiles``: v_x* = v_x / (shear_rate l_y) (with the expected linear profile
y* - 1/2: the mean flow is zero at mid-height here), phi* = phi / phi_bar,
omega* = omega / omega_bar and sigma* = sigma / sigma_bar for sigma_xx, sigma_yy
(pressure-tensor components) and sigma_xy (the shear stress), bars the box averages of
the run's results; error bars one standard error.
"""

import math

import numpy as np

from .errors import GranflowError


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise GranflowError("plots need matplotlib: pip install 'granflow[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def snapshot(path, out):
    """Draw the stored state of the run file ``path`` into the image file ``out``."""
    from .io.read import stored_state

    plt = _pyplot()
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Rectangle

    scene, state = stored_state(path)
    lx, ly = (float(v) for v in state.box)
    offsets, diameters = scene.shape.disks()
    c, s = np.cos(state.angles), np.sin(state.angles)
    centres = [state.positions + np.column_stack([c * ox - s * oy, s * ox + c * oy])
               for ox, oy in offsets]
    colour = np.mod(state.angles, math.pi) / math.pi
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
                    values.append(colour[k])
    fig, ax = plt.subplots(figsize=(6, 6 * ly / lx))
    coll = PatchCollection(patches, cmap="twilight", edgecolor="k", linewidth=0.3)
    coll.set_array(np.array(values))
    coll.set_clim(0.0, 1.0)
    ax.add_collection(coll)
    coll.set_clip_path(Rectangle((0, 0), lx, ly, transform=ax.transData))
    ax.add_patch(Rectangle((0, 0), lx, ly, fill=False, edgecolor="k", linewidth=1.0))
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    ax.set_xlabel("x / D")
    ax.set_ylabel("y / D")
    ax.set_title(f"N = {state.n}, t = {state.time:.4g}")
    fig.colorbar(coll, ax=ax, fraction=0.046, label="orientation (angle mod pi) / pi")
    fig.savefig(out, dpi=150, bbox_inches="tight")
    plt.close(fig)


def profiles(path, out):
    """Plot the profiles of the run file ``path`` (figure 3) into ``out``."""
    from .io import load
    from .io.read import stored_state

    plt = _pyplot()
    results = load(path)
    prof = results.profiles
    if not prof:
        raise GranflowError(f"{path} holds no profiles yet (no sample was taken, or the "
                            "run measured no Profiles observable)")
    scene, state = stored_state(path)
    ly = float(state.box[1])
    gamma = scene.boundary.shear_rate or 1.0
    y = np.asarray(prof["y"].value) / ly

    def mean_of(name, key):
        if name in results:
            return float(results[name].value)
        return float(np.mean(prof[key].value))

    phi_bar = float(np.mean(prof["area_fraction"].value))
    series = [
        ("v_x", r"$v_x^* = v_x/(\dot\gamma l_y)$", "o", gamma * ly),
        ("area_fraction", r"$\phi^* = \phi/\bar\phi$", "^", phi_bar),
        ("omega", r"$\omega^* = \omega/\bar\omega$", "v", mean_of("omega_mean", "omega")),
        ("P_xx", r"$\sigma_{xx}^*$", "<", mean_of("sxx", "P_xx")),
        ("P_yy", r"$\sigma_{yy}^*$", ">", mean_of("syy", "P_yy")),
        ("shear_stress", r"$\sigma_{xy}^*$", "D", mean_of("shear_stress", "shear_stress")),
    ]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for key, label, marker, scale in series:
        est = prof[key]
        ax.errorbar(y, np.asarray(est.value) / scale, yerr=np.asarray(est.error) / abs(scale),
                    marker=marker, linestyle="none", capsize=2, label=label)
    ax.plot([0, 1], [-0.5, 0.5], "k--", linewidth=0.8, label=r"$y^* - 1/2$")
    ax.set_xlabel(r"$y^* = y / l_y$")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=8, ncol=2)
    ax.set_title(f"profiles in {len(y)} slabs, strain {results.info.get('strain', 0):g}")
    fig.savefig(out, dpi=150, bbox_inches="tight")
    plt.close(fig)
