"""Draws docs/figures/layers.svg, the layers of granflow (docs/architecture.md).

    python docs/figures/layers.py

Each layer imports only the layers below it (tests/test_layers.py checks it, and
LAYERS below follows its order); the labels between two layers name what crosses that
boundary. Needs matplotlib (the ``plot`` extra).
"""

import pathlib

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.fonttype"] = "none"  # text stays text: small, selectable
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402

OUT = pathlib.Path(__file__).with_suffix(".svg")

# top to bottom, as tests/test_layers.py orders them: (layer, modules, what the layer
# below hands up to it)
LAYERS = [
    ("command line", "cli.py: granflow run / summary / snapshot / profiles / study / "
     "plugins / bench", "the bench suites"),
    ("benchmarks", "bench/ (speed, accuracy, growth; engine/: one engine detail each)",
     "the public API: import granflow as gf"),
    ("public API", "__init__.py (the names of docs/api.md)",
     "Study, load_study, paper_figures, paper_checks"),
    ("studies", "study.py (grids x seeds, pool or dask), figures.py, reproduction.py",
     "the contract kit, the run keys, the figures of a run file"),
    ("tools", "testing/, config.py (run keys, built-in scene), plots.py",
     "Simulation, initial_state, resume"),
    ("simulation", "simulation.py (Simulation), initial.py (initial_state), resume.py",
     "RunFile, the run's output; load(path) -> Results"),
    ("files", "io/ (run files: layout, write, read)",
     "RunRecord: settings, progress, results, checkpoint"),
    ("run driver", "run.py (Run: equilibrate, measure, checkpoint), stopping.py",
     "estimates with errors by name (Results); when a run is steady"),
    ("measurement", "observables/, results.py, equilibration.py",
     "engine: advance(duration) -> CollisionLog, state(), checkpoint()"),
    ("engines", "integrators/ (EventDriven, Retrospective)",
     "params() arrays and kernels(): numba functions (the kernel contract)"),
    ("components", "shapes/, rules/, boundaries/, scene.py, contact.py",
     "State, CollisionLog, Estimate, errors, the registry, codegen"),
    ("foundation", "errors.py, state.py, collision_log.py, statistics.py, registry.py, "
     "codegen.py, progress.py", None),
]

COLOURS = ["#dde3f7", "#d9e8f5", "#d6eef0", "#dcefdc", "#eaf3d2", "#e6ddf3", "#f6d6e6",
           "#fbe5c8", "#fde9c9", "#fdf3c4", "#eeeeee", "#e0e0e0"]


def draw():
    height, gap, top = 0.88, 0.46, 14.5
    bottom = top - len(LAYERS) * (height + gap) + gap - 0.45   # room for the footnote
    fig = Figure(figsize=(9.0, 0.76 * (14.8 - bottom)))
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, 10)
    ax.set_ylim(bottom, 14.8)
    ax.axis("off")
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
    ax.text(0.4, bottom + 0.15, "solid arrow: imports and calls down;  dashed arrow: what the lower "
            "layer hands up (label). Each layer imports only layers below it.",
            fontsize=8.5, color="#555555", ha="left", va="bottom")
    fig.savefig(OUT, metadata={"Date": None})
    return OUT


if __name__ == "__main__":
    print(draw())
