"""Figures of a run file: the bodies, the profiles across the channel, the time series
of T and S, and the distribution of orientations, as PNGs.

    python examples/plot_results.py run.h5           # figures of an existing run file
    python examples/plot_results.py                  # first runs the default scene
                                                     # (216 dumbbells, strain 20; ~1 min)
    python examples/plot_results.py --quick          # a tiny run first (seconds)

Writes <stem>_snapshot.png, <stem>_profiles.png (``granflow.plots``, the paper's
figures 2 and 3), <stem>_series.png and <stem>_orientation.png (matplotlib, below)
next to the run file. Needs matplotlib (``pip install 'granflow[plot]'``).

Units: D = m = 1, tau = 1 / shear rate.
"""

import argparse
import json
import math
import os

import h5py
import matplotlib.pyplot as plt
import numpy as np

import granflow as gf
import granflow.plots

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("run_file", nargs="?", help="a run file (default: run one first)")
parser.add_argument("--quick", action="store_true", help="a tiny run (seconds), for a test")
args = parser.parse_args()

path = args.run_file
if path is None:
    path = "plot_results_quick.h5" if args.quick else "plot_results.h5"
    if not os.path.exists(path):  # an existing run file is never overwritten
        n, strain, equilibrate = (40, 4, 2) if args.quick else (216, 20, "auto")
        scene = gf.Scene(shape=gf.FusedDisks.dumbbell(aspect=1.0),
                         rule=gf.NormalRestitution(0.8),
                         boundary=gf.LeesEdwards(shear_rate=1.0))
        sim = gf.Simulation(scene, gf.initial_state(scene, n=n, area_fraction=0.5, seed=1))
        sim.run(strain=strain, equilibrate=equilibrate, out=path, seed=1, progress=False)
stem = os.path.splitext(path)[0]
res = gf.load(path)

# -- the paper's figures, ready-made --------------------------------------------------
granflow.plots.snapshot(path, out=f"{stem}_snapshot.png")
granflow.plots.profiles(path, out=f"{stem}_profiles.png")

# -- own figures from the run file (its layout: docs/format.md) ---------------------
with h5py.File(path, "r") as f:
    n_bodies, phi = int(f.attrs["n_bodies"]), float(f.attrs["area_fraction"])
    shape, rule, boundary = (json.loads(f.attrs[k]) for k in ("shape", "rule", "boundary"))
    temperature = f["observables/temperature"]
    t_sample, t_series = temperature["time"][()], temperature["series/T"][()]
    s_series = f["observables/order/series/S_snapshot"][()]
    probes = {k: f[f"equilibration/{k}"][()] for k in ("T", "S")}
    probe_every = float(f["equilibration"].attrs.get("sample_every", 0.1))

rate = boundary.get("shear_rate", 0.0)
if shape["type"] == "FusedDisks" and len(shape["offsets"]) == 2:
    arm = np.subtract(*shape["offsets"])
    body = f"dumbbells L/D {math.hypot(*arm) / shape['diameters'][0]:g}"
else:
    body = f"{shape['type']} bodies"
title = (f"{n_bodies} {body}, area fraction {phi:.3g}, e {rule.get('e', '?')}, "
         + (f"Lees-Edwards shear rate {rate:g}" if rate else "periodic box"))
clock = rate if rate else 1.0           # time -> strain (time itself without shear)
word = "strain" if rate else r"time ($\tau$)"
cut = int(res.info["cut"])              # samples dropped as the transient

fig, (ax_t, ax_s) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
for ax, series, probe, name, label in (
        (ax_t, t_series, probes["T"], "T", r"granular temperature $T$ (m D$^2$/$\tau^2$)"),
        (ax_s, s_series, probes["S"], "S", r"order parameter $S$ (dimensionless)")):
    if len(probe):  # the automatic equilibration's probes (not measured)
        ax.plot(probe_every * np.arange(1, len(probe) + 1), probe, color="0.6",
                linewidth=0.8, label="equilibration probes")
    strain = t_sample * clock
    ax.plot(strain[:cut + 1], series[:cut + 1], color="C1", linewidth=0.8,
            label="cut (transient)")
    ax.plot(strain[cut:], series[cut:], color="C0", linewidth=0.8, label="measured")
    est = res[name]
    ax.axhspan(est.value - est.error, est.value + est.error, color="C3", alpha=0.25)
    ax.axhline(est.value, color="C3", linewidth=1.0,
               label=f"{name} = {est.value:.3g} $\\pm$ {est.error:.2g}")
    ax.set_ylabel(label)
    ax.legend(fontsize=7, loc="best")
ax_s.set_xlabel(word)
ax_s.text(0.01, 0.02, "per-snapshot S; the result S is that of the mean order tensor",
          transform=ax_s.transAxes, fontsize=7, color="0.3")
fig.suptitle(title, fontsize=9)
fig.tight_layout()
fig.savefig(f"{stem}_series.png", dpi=150)
plt.close(fig)

if "order" in res.histograms:  # bodies with an orientation
    hist = res.histograms["order"]["P_theta"]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(np.degrees(hist.centres), np.radians(hist.density),
                yerr=np.radians(hist.error), marker="o", markersize=3, capsize=2,
                linestyle="-", linewidth=0.8)
    ax.axvline(np.degrees(res["theta_p"].value), color="C3", linestyle="--",
               label=rf"director $\theta_p$ = {np.degrees(res['theta_p'].value):.1f}$^\circ$")
    ax.set_xlabel(r"orientation $\theta$ of the body axis to the flow (degrees)")
    ax.set_ylabel(r"probability density $P(\theta)$ (1/degree)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    ax.set_title(f"{title}\nS = {res['S'].value:.3g} $\\pm$ {res['S'].error:.2g}",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(f"{stem}_orientation.png", dpi=150)
    plt.close(fig)

for kind in ("snapshot", "profiles", "series", "orientation"):
    if os.path.exists(f"{stem}_{kind}.png"):
        print(f"wrote {stem}_{kind}.png")
