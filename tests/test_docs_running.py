"""docs/running.md's table of the default scene is what `granflow run` gives today.

The default scene (``granflow.config.DEFAULTS``) is run as the command runs it and
its results are printed as the page prints them (``table``); the page must hold that
table exactly. The run is deterministic for one machine and build, so a change of the
engine, the observables or the statistics that moves a number shows up here. To
regenerate the page's table: ``python tests/test_docs_running.py``.
"""

import pathlib

import granflow as gf
from granflow import config

PAGE = pathlib.Path(__file__).resolve().parents[1] / "docs" / "running.md"
BEGIN, END = "<!-- default-scene table: begin -->", "<!-- default-scene table: end -->"
LEFT = ("S", "theta_p", "T", "Tx", "Ty", "Tw", "nu", "omega_mean", "dissipation", "p_over_T")
RIGHT = ("p", "sxx", "syy", "sxy", "syx", "sxy_over_p", "N1_over_p", "antisymmetry",
         "energy_balance", "p_over_nu_sqrtT")


def default_results():
    cfg = config.merged({})
    scene = config.build_scene(cfg)
    sim = gf.Simulation(scene, gf.initial_state(scene, cfg["n"], cfg["area_fraction"],
                                                seed=cfg["seed"]))
    return sim.run(strain=cfg["strain"], equilibrate=cfg["equilibrate"],
                   sample_every=cfg["sample_every"], progress=False)


def table(res):
    """The page's table: value to 4 significant digits, error to 2, * if the error is
    a lower bound (or the series drifts)."""
    def cell(name):
        e = res[name]
        units = res.units[name]
        label = name if units == "1" else f"{name} ({units})"
        return f"{label} | {e.value:.4g} | {e.error:.2g}{'' if e.trusted else '*'}"

    lines = ["| result | value | error | | result | value | error |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {cell(a)} | | {cell(b)} |" for a, b in zip(LEFT, RIGHT)]
    info = res.info
    lines += ["", f"Equilibration: steady after strain {info['equilibrate_strain']:g}; "
              f"measured strain {info['strain']:g} in {info['samples']} samples, the first "
              f"{info['cut']} cut as transient; {info['collisions']} collisions."]
    return "\n".join(lines)


def page_table():
    text = PAGE.read_text()
    return text[text.index(BEGIN) + len(BEGIN):text.index(END)].strip()


def test_the_page_shows_what_the_default_scene_gives():
    assert page_table() == table(default_results()), (
        "docs/running.md's default-scene table is out of date: regenerate it with "
        "`python tests/test_docs_running.py`")


if __name__ == "__main__":
    text = PAGE.read_text()
    new = table(default_results())
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    PAGE.write_text(f"{head}{BEGIN}\n{new}\n{END}{tail}")
    print(new)
