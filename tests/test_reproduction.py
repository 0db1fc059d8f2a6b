"""The paper's statements checked against a study (granflow.reproduction): verdicts on
synthetic tables built to follow the paper's laws (every check agrees) or to break one
(that check differs), the seeds' agreement with their blocking errors on draws whose
errors are known, and the files of ``granflow study figures``."""

import csv
import math
import os
import types

import numpy as np
import pytest

from granflow import figures, reproduction

PHIS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
ASPECTS = (0.0, 0.25, 0.5, 0.75, 1.0)
ES = (0.98, 0.95, 0.9, 0.8, 0.7, 0.6)


def paper_like(phi, ld, e, t_scale=1.0, s_scale=1.0):
    """A row following the paper's laws: S = 0.7 (L/D)^(1 - phi/2) (1 - e^2)^(0.5 -
    0.3 phi) phi^2 / (phi^2 + 0.1), T phi^2 (1 - e^2) = 0.1 (1 + 0.2 phi), T_x/T =
    1 + 0.2 q, T_y/T = T_w/T = 1 - 0.1 q (q = 1 - e^2); errors 1 %."""
    q = 1 - e * e
    values = {"T": t_scale * 0.1 * (1 + 0.2 * phi) / (phi ** 2 * q)}
    values.update(Tx=values["T"] * (1 + 0.2 * q), Ty=values["T"] * (1 - 0.1 * q))
    if ld > 0:
        values["S"] = (s_scale * 0.7 * ld ** (1 - phi / 2) * q ** (0.5 - 0.3 * phi)
                       * phi ** 2 / (phi ** 2 + 0.1))
        values["Tw"] = values["T"] * (1 - 0.1 * q)
    row = {"shape": "disk" if ld == 0 else "dumbbell", "aspect": ld or None, "n": 216,
           "area_fraction": phi, "restitution": e, "shear_rate": 1.0,
           "scene": f"phi{phi}-ld{ld}-e{e}", "cpu_s": 1.0}
    for name, value in values.items():
        row[name], row[f"{name}_err"] = value, 0.01 * value
    return row


def grid(**kw):
    return [paper_like(phi, ld, e, **kw) for phi in PHIS for ld in ASPECTS for e in ES]


def checks_of(rows):
    fits = figures.power_law_fits(rows, say=lambda _: None)
    return {c.paper.split(":")[0]: c for c in reproduction.paper_checks(rows, fits)}


def test_a_table_that_follows_the_papers_laws_agrees_with_every_check():
    checks = checks_of(grid())
    # the statements on S, the fits and the temperatures have their scenes; those on
    # frequencies, stresses and spins do not (the table has no such columns)
    assert len(checks) == 9
    assert all(c.agrees for c in checks.values()), [
        (c.paper, c.granflow) for c in checks.values() if not c.agrees]
    slopes = [math.log(paper_like(0.2, ld, e)["S"] / paper_like(0.1, ld, e)["S"])
              / math.log(2) for ld in ASPECTS[1:] for e in ES]
    text = checks["S increases as phi^2 at low area fractions"].granflow
    assert f"24 (L/D, e); single ones {min(slopes):.2f} ... {max(slopes):.2f}" in text


def test_breaking_a_law_makes_its_check_differ():
    hot = checks_of(grid(t_scale=2.0))
    assert hot["T phi^2 (1 - e^2) is close to 0.1 and varies little with e and L/D for "
               "area fractions up to about 0.3"].agrees is False
    ordered = checks_of(grid(s_scale=2.0))
    assert ordered["the order parameter S is at most about 0.5"].agrees is False
    assert ordered["S increases as phi^2 at low area fractions"].agrees is True


def test_checks_md_is_a_table_with_five_cells_a_row(tmp_path):
    rows = grid()
    fits = figures.power_law_fits(rows, say=lambda _: None)
    path = tmp_path / "checks.md"
    reproduction.write_checks(reproduction.paper_checks(rows, fits), {}, path)
    lines = path.read_text().splitlines()
    assert len(lines) == 2 + 9
    assert all(line.count("|") == 6 for line in lines)


def test_the_seeds_agreement_measures_the_errors():
    rng = np.random.default_rng(3)
    sigma = 0.2

    def results(value):
        return {"T": types.SimpleNamespace(value=value, error=sigma)}

    def runs(true_sigma):
        return {k: [results(rng.normal(1, true_sigma)), results(rng.normal(1, true_sigma))]
                for k in range(400)}

    right = reproduction.seed_agreement(runs(sigma), names=("T",))["T"]
    assert right["scenes"] == 400
    # rms of 400 unit normals: 1 within 3 standard errors (1 / sqrt(2 x 400))
    assert right["rms_z"] == pytest.approx(1.0, abs=3 / math.sqrt(800))
    assert right["within_2"] == pytest.approx(0.954, abs=3 * math.sqrt(0.046 * 0.954 / 400))
    under = reproduction.seed_agreement(runs(2 * sigma), names=("T",))["T"]
    assert under["rms_z"] == pytest.approx(2.0, abs=6 / math.sqrt(800))


def test_the_committed_checks_follow_from_the_committed_table(tmp_path):
    """docs/paper/checks.md (the table of statements) is what paper_checks makes of
    docs/paper/grid.csv, the full grid's table (docs/reproduction.md quotes both)."""
    paper = os.path.join(os.path.dirname(__file__), "..", "docs", "paper")
    text = {"shape", "scene", "err_from"}
    with open(os.path.join(paper, "grid.csv")) as f:
        rows = [{k: (v if k in text else None if v == "" else float(v))
                 for k, v in row.items()} for row in csv.DictReader(f)]
    assert len(rows) == 210
    fits = figures.power_law_fits(rows, say=lambda _: None)
    path = tmp_path / "checks.md"
    reproduction.write_checks(reproduction.paper_checks(rows, fits), {}, path)
    with open(path) as f:
        made = f.read().strip().splitlines()
    with open(os.path.join(paper, "checks.md")) as f:
        committed = f.read().split("\n\nSeeds against")[0].strip().splitlines()
    assert made == committed
