"""Draws docs/figures/layers.svg, the layers of granflow (docs/architecture.md).

    python docs/figures/layers.py

Each layer imports only the layers below it; the labels between two layers name what
crosses that boundary. Needs matplotlib (the ``plot`` extra).
"""

import pathlib

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.fonttype"] = "none"  # text stays text: small, selectable
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402

OUT = pathlib.Path(__file__).with_suffix(".svg")

# top to bottom: (layer, modules, what the layer below hands up to it)
LAYERS = [
    ("command line", "cli.py, config.py (run keys), plots.py",
     "load(path) -> Results, the run-file writer, the bench suites"),
    ("files and studies", "io/ (run files: write, load, resume), bench/ (speed, accuracy, growth)",
     "a run's record (settings, progress, results, checkpoint)"),
    ("run driver", "run.py (Run: equilibrate, measure, stop, checkpoint), equilibration.py, progress.py",
     "estimates with errors, by name (Results)"),
    ("observables", "observables/ (Observable protocol, the paper's set), statistics.py, results.py",
     "synchronised State and CollisionLog of each interval"),
    ("Simulation", "simulation.py, scene.py, state.py, initial.py, collision_log.py",
     "engine: advance(duration), state(), counters, checkpoint()"),
    ("engines", "integrators/ (EventDriven, Retrospective), codegen.py, contact.py",
     "params() arrays and kernels(): numba functions (the kernel contract)"),
    ("components", "shapes/, rules/, boundaries/ (attrs classes; plugins register in registry.py)",
     None),
]

COLOURS = ["#d9e8f5", "#dcefdc", "#fbe5c8", "#f6d6e6", "#e6ddf3", "#fdf3c4", "#e0e0e0"]


def draw():
    fig = Figure(figsize=(9.0, 8.2))
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10.4)
    ax.axis("off")
    height, gap, top = 0.95, 0.5, 10.1
    for k, (name, modules, below) in enumerate(LAYERS):
        y = top - k * (height + gap) - height
        ax.add_patch(FancyBboxPatch((0.4, y), 9.2, height,
                                    boxstyle="round,pad=0.02,rounding_size=0.12",
                                    facecolor=COLOURS[k], edgecolor="#444444", lw=1.0))
        ax.text(0.6, y + height * 0.66, name, fontsize=12.5, fontweight="bold",
                va="center", ha="left", color="#222222")
        ax.text(0.6, y + height * 0.28, modules, fontsize=9.3, va="center", ha="left",
                color="#333333", family="monospace")
        if below is not None:
            ya, yb = y, y - gap
            ax.annotate("", xy=(1.2, yb + 0.02), xytext=(1.2, ya - 0.02),
                        arrowprops=dict(arrowstyle="-|>", color="#555555", lw=1.2))
            ax.annotate("", xy=(1.6, ya - 0.02), xytext=(1.6, yb + 0.02),
                        arrowprops=dict(arrowstyle="-|>", color="#999999", lw=1.0,
                                        linestyle=(0, (3, 2))))
            ax.text(1.85, (ya + yb) / 2, below, fontsize=9, style="italic",
                    va="center", ha="left", color="#444444")
    ax.text(0.4, 0.12, "solid arrow: imports and calls down;  dashed arrow: what the lower "
            "layer hands up (label).  errors.py, registry.py: used by every layer",
            fontsize=8.5, color="#555555", ha="left", va="bottom")
    fig.savefig(OUT, metadata={"Date": None})
    return OUT


if __name__ == "__main__":
    print(draw())
