"""``granflow bench accuracy``: speed against error of the two integrators.

The results and conclusions of the full sweep are in docs/accuracy.md.

For each scene of ``SCENES`` (N = 216 dumbbells, Lees-Edwards shear rate 1, seed 1):

1. **base state**: ``initial_state``, then ``BASE_EQUILIBRATE`` strain of
   ``EventDriven``, unobserved. Every run below starts from this state, runs
   ``OWN_EQUILIBRATE`` strain of its own integrator unobserved (so that it reaches its
   own steady state, which may differ from the exact one), then measures.
2. **reference**: ``EventDriven`` over ``reference_strain``. Its collision frequency
   nu gives the mean free time tau = 1 / nu.
3. **sweep**: ``Retrospective(dt, adaptive, diagnose=False)`` for dt = f tau, f in
   ``DT_FRACTIONS``, both with halving (``adaptive=True``, the paper's method) and
   with a fixed step (``adaptive=False``), over ``strain``. The error of a result X is
   X - X_ref, with sigma = sqrt(sigma_run^2 + sigma_ref^2) beside it: |error| well
   above sigma is bias, below it noise.
4. **target**: ``EventDriven``'s own cost to reach S +- ``TARGET["S"]`` (absolute) and
   T +- ``TARGET["T"]`` (relative), with ``Simulation.run(target_error=...)`` (the
   errors are blocking errors, checked every 16 samples).
5. **TC model** (``TC_SCENES``, area fraction 0.7, e = 0.6): ``EventDriven`` with the
   plain rule and with ``TCModel(rule, contact_time)`` for the contact times of
   ``TC_TIMES``; where the plain rule collapses the strain it reached is reported. The
   base state of these scenes is equilibrated with the largest contact time (the plain
   rule may collapse while equilibrating).

A run whose CPU time passes ``RUN_BUDGET_S`` stops measuring at the next multiple of
``BUDGET_PIECE`` strain and says so (``over_budget``): a time-stepped integrator can
slow down without bound where collisions crowd (each body collides at most once per
step). Cost is CPU time (``time.process_time``: the machine is shared, so wall time measures
the neighbours too; both are reported) of the whole run including its own
equilibration, and ``speed`` = strain run per CPU second. Measured results: S, T, p,
nu and s_xy / p (``sxy_over_p``, ``granflow.results``), from the observables
``OrientationalOrder``, ``GranularTemperature``, ``CollisionFrequency`` and ``Stress``
sampled every ``SAMPLE_EVERY``; errors by blocking after the MSER cut
(``granflow.statistics``). Compilation is excluded: each integrator and scene type is
compiled by a throwaway simulation before its first timed run.

Output: one line per run (``--json``: one JSON object per line); with ``--out PREFIX``
also ``PREFIX.json`` (all records), ``PREFIX.png`` (the speed-against-error plot) and
the generated part of ``PREFIX.md`` between ``MD_BEGIN`` and ``MD_END`` (text outside
the markers is kept, so the conclusions written there survive a re-run).
"""

import json
import math
import time
from pathlib import Path

import granflow as gf

from ..errors import GranflowError, InelasticCollapse
from ..observables import CollisionFrequency, GranularTemperature, OrientationalOrder, Stress
from ..plots import _matplotlib

N = 216
SEED = 1
SAMPLE_EVERY = 0.1
BASE_EQUILIBRATE = 20.0
OWN_EQUILIBRATE = 5.0
RESULTS = ("S", "T", "p", "nu", "sxy_over_p")
RELATIVE = {"T", "p", "nu"}   # results with units: errors relative to the reference
TARGET = {"S": 0.005, "T": 0.01}
TARGET_MAX_STRAIN = 5000.0
#: CPU seconds after which a run stops measuring (checked every BUDGET_PIECE strain)
RUN_BUDGET_S = {"full": 300.0, "quick": 60.0}
BUDGET_PIECE = 2.0
MD_BEGIN = "<!-- granflow bench accuracy: generated, begin -->"
MD_END = "<!-- granflow bench accuracy: generated, end -->"


def _scene_spec(area_fraction, aspect, restitution, strain, reference_strain):
    return {"name": f"phi{area_fraction:g}-LD{aspect:g}-e{restitution:g}",
            "area_fraction": area_fraction, "aspect": aspect, "restitution": restitution,
            "strain": strain, "reference_strain": reference_strain}


#: (mode) -> scenes of the sweep; strains measured after OWN_EQUILIBRATE
SCENES = {
    "full": [_scene_spec(0.3, 1.0, 0.8, 200.0, 1000.0),
             _scene_spec(0.7, 1.0, 0.8, 40.0, 600.0),
             _scene_spec(0.3, 0.5, 0.6, 200.0, 1000.0),
             _scene_spec(0.7, 0.5, 0.6, 40.0, 600.0)],
    "quick": [_scene_spec(0.3, 1.0, 0.8, 40.0, 200.0),
              _scene_spec(0.7, 0.5, 0.6, 12.0, 100.0)],
}
#: dt / tau of the sweep
DT_FRACTIONS = {"full": (2.0, 0.5, 0.125, 0.03125), "quick": (0.5, 0.03125)}
TC_SCENES = {"full": [_scene_spec(0.7, 0.5, 0.6, 200.0, 0.0),
                      _scene_spec(0.7, 1.0, 0.6, 200.0, 0.0)],
             "quick": [_scene_spec(0.7, 1.0, 0.6, 30.0, 0.0)]}
TC_TIMES = {"full": (1e-6, 1e-5, 1e-4, 1e-3), "quick": (1e-5, 1e-3)}


def add_arguments(parser):
    """The flags of ``granflow bench accuracy`` (on the bench parser)."""
    parser.add_argument("--out", metavar="PREFIX",
                        help="accuracy: write PREFIX.md (generated part), PREFIX.png and "
                             "PREFIX.json, e.g. docs/accuracy")


# ------------------------------------------------------------------------ the runs

def _scene(gf, spec, contact_time=None):
    rule = gf.NormalRestitution(spec["restitution"])
    if contact_time is not None:
        rule = gf.TCModel(rule, contact_time)
    return gf.Scene(gf.FusedDisks.dumbbell(spec["aspect"]), rule, gf.LeesEdwards(1.0))


def _observables():
    return [OrientationalOrder(), GranularTemperature(), CollisionFrequency(), Stress()]


class _Runner:
    """Timed runs from base states, with compilation kept out of the timings."""

    def __init__(self, n=N, seed=SEED, budget=math.inf):
        self.gf = gf
        self.n = n
        self.seed = seed
        self.budget = budget
        self._compiled = set()

    def base_state(self, scene, area_fraction):
        """initial_state, then BASE_EQUILIBRATE strain of EventDriven."""
        state = self.gf.initial_state(scene, self.n, area_fraction, seed=self.seed)
        sim = self.gf.Simulation(scene, state)
        sim.advance(BASE_EQUILIBRATE, record=False)
        return sim.state

    def _warm(self, scene, state, integrator):
        """Compile (or load) the loops this run will use, outside its timing."""
        key = (type(scene.rule).__name__, type(integrator).__name__)
        if key not in self._compiled:
            sim = self.gf.Simulation(scene, state, integrator)
            sim.advance(1e-6, record=True)
            sim.advance(1e-6, record=False)
            self._compiled.add(key)

    def run(self, scene, state, integrator, strain, target_error=None):
        """One timed run: a record of cost, counts and results (value, error)."""
        self._warm(scene, state, integrator)
        sim = self.gf.Simulation(scene, state, integrator)
        cpu0, wall0 = time.process_time(), time.perf_counter()
        record = {"n": self.n, "collapsed_at_strain": None, "over_budget": False}
        measured, observables, res = 0.0, _observables(), None
        try:
            while True:
                measured = min(strain, measured + BUDGET_PIECE)
                res = sim.run(measured, equilibrate=OWN_EQUILIBRATE,
                              sample_every=SAMPLE_EVERY, progress=False,
                              observables=observables, target_error=target_error)
                if measured >= strain or res.info["stopped_by"] == "target":
                    break
                if time.process_time() - cpu0 > self.budget:
                    record["over_budget"] = True
                    break
        except InelasticCollapse:
            record["collapsed_at_strain"] = sim.time * scene.boundary.shear_rate
            res = None
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
        collisions = sim.counters["collisions"]
        record.update(
            cpu_s=cpu, wall_s=wall, collisions=collisions,
            collisions_per_s=collisions / cpu if cpu > 0 else math.nan,
            strain_run=sim.time * scene.boundary.shear_rate,
            speed=sim.time * scene.boundary.shear_rate / cpu if cpu > 0 else math.nan)
        if res is not None:
            record["strain"] = res.info["strain"]
            record["values"] = {k: [float(res[k].value), float(res[k].error)]
                                for k in RESULTS}
            record["converged"] = {k: bool(res[k].converged) for k in RESULTS}
        if "steps" in sim.counters:
            c = sim.counters
            record["counters"] = {k: c[k] for k in (
                "steps", "attempts", "halvings", "dropped", "overlap_steps",
                "overlap_pairs", "max_overlap", "no_root", "grazing")}
        return record


def _errors(values, reference):
    """name -> [X - X_ref (relative for RELATIVE), sigma of that difference]."""
    out = {}
    for k in RESULTS:
        (v, e), (r, er) = values[k], reference[k]
        d, s = v - r, math.hypot(e, er)
        if k in RELATIVE:
            d, s = d / r, s / abs(r)
        out[k] = [d, s]
    return out


def measure(mode="full", n=N, scenes=None, dt_fractions=None, tc_scenes=None,
            tc_times=None, emit=print):
    """Every run of the bench; returns the records (and ``emit``s each as it ends)."""
    scenes = SCENES[mode] if scenes is None else scenes
    dt_fractions = DT_FRACTIONS[mode] if dt_fractions is None else dt_fractions
    tc_scenes = TC_SCENES[mode] if tc_scenes is None else tc_scenes
    tc_times = TC_TIMES[mode] if tc_times is None else tc_times
    runner = _Runner(n, budget=RUN_BUDGET_S[mode])
    gf = runner.gf
    records = []

    def keep(record):
        records.append(record)
        emit(record)

    for spec in scenes:
        scene = _scene(gf, spec)
        base = runner.base_state(scene, spec["area_fraction"])
        ref = runner.run(scene, base, gf.EventDriven(), spec["reference_strain"])
        ref.update(section="reference", scene=spec["name"], integrator="EventDriven")
        keep(ref)
        tau = 1.0 / ref["values"]["nu"][0]
        for adaptive in (True, False):
            for f in dt_fractions:
                r = runner.run(scene, base, gf.Retrospective(
                    f * tau, adaptive=adaptive, diagnose=False), spec["strain"])
                r.update(section="sweep", scene=spec["name"], integrator="Retrospective",
                         adaptive=adaptive, dt=f * tau, dt_over_tau=f,
                         speed_ratio_to_event_driven=r["speed"] / ref["speed"],
                         errors=_errors(r["values"], ref["values"]))
                keep(r)
        t = runner.run(scene, base, gf.EventDriven(), TARGET_MAX_STRAIN,
                       target_error=TARGET)
        t.update(section="target", scene=spec["name"], integrator="EventDriven",
                 target=TARGET)
        keep(t)
    for spec in tc_scenes:
        base = runner.base_state(_scene(gf, spec, max(tc_times)), spec["area_fraction"])
        for ct in (None, *sorted(tc_times)):
            r = runner.run(_scene(gf, spec, ct), base, gf.EventDriven(), spec["strain"])
            r.update(section="tc", scene=spec["name"], integrator="EventDriven",
                     contact_time=ct)
            keep(r)
    return records


# ------------------------------------------------------------------------ reporting

def _pm(value, error, digits=3):
    return f"{value:.{digits}g} ± {error:.2g}"


def _err_cell(name, d, s):
    """An error cell: % for relative results, absolute otherwise; bold if > 3 sigma."""
    text = f"{100 * d:+.2f} ± {100 * s:.2f} %" if name in RELATIVE else f"{d:+.4f} ± {s:.4f}"
    return f"**{text}**" if abs(d) > 3.0 * s else text


def line(r):
    """The text line of one record."""
    head = f"{r['section']:<9} {r['scene']:<18} {r['integrator']:<13}"
    if r["section"] == "sweep":
        head += f" {'halving' if r['adaptive'] else 'fixed':<7} dt/tau {r['dt_over_tau']:<7g}"
    if r["section"] == "tc":
        head += f" contact_time {r['contact_time']}"
    cost = (f" {r['cpu_s']:7.1f} CPU s  {r['speed']:8.3g} strain/CPU s  "
            f"{r['collisions_per_s']:8.3g} coll/CPU s")
    if r.get("values") is None:
        return head + cost + f"  collapsed at strain {r['collapsed_at_strain']:.3g}"
    if r["over_budget"]:
        cost += f"  (CPU budget spent: measured strain {r['strain']:g} only)"
    vals = "  ".join(f"{k} {_pm(*r['values'][k])}" for k in RESULTS)
    if r["section"] == "target":
        vals = f"strain {r['strain']:g} to S ± {TARGET['S']}, T ± {TARGET['T']:.0%}  " + vals
    return head + cost + "  " + vals


def _md_tables(records, command):
    refs = {r["scene"]: r for r in records if r["section"] == "reference"}
    n = records[0]["n"] if records else N
    out = [f"Made by `{command}` on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
           f"N = {n} dumbbells, Lees-Edwards shear rate 1, seed {SEED}; cost = CPU "
           "seconds including the run's own equilibration; errors one sigma; an error "
           "in bold is more than 3 sigma from the reference (bias, not noise).", ""]
    out += ["### Reference (EventDriven)", "",
            "| scene | strain | CPU s / strain | collisions / CPU s | tau = 1/nu | S | T "
            "| p | nu | s_xy/p |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in refs.items():
        v = r["values"]
        out.append(f"| {name} | {r['strain']:g} | {1 / r['speed']:.3g} | "
                   f"{r['collisions_per_s']:.3g} | {1 / v['nu'][0]:.3g} | "
                   + " | ".join(_pm(*v[k], 4) for k in RESULTS) + " |")
    out += ["", "### Retrospective against the reference", "",
            "Errors: S and s_xy/p absolute; T, p, nu relative to the reference.", "",
            "| scene | step | dt/tau | dt | CPU s / strain | speed vs ED | "
            "attempts / step | CPU us / attempt | dropped / collision | steps left "
            "overlapping | error S "
            "| error T | error p | error nu | error s_xy/p |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in (r for r in records if r["section"] == "sweep"):
        c, e = r["counters"], r["errors"]
        out.append(
            f"| {r['scene']} | {'halving' if r['adaptive'] else 'fixed'} | "
            f"{r['dt_over_tau']:g} | {r['dt']:.3g} | {1 / r['speed']:.3g}"
            f"{' (budget: strain ' + format(r['strain'], 'g') + ')' if r['over_budget'] else ''} | "
            f"{r['speed_ratio_to_event_driven']:.3g} | {c['attempts'] / c['steps']:.2f} | "
            f"{1e6 * r['cpu_s'] / c['attempts']:.0f} | "
            f"{c['dropped'] / max(r['collisions'], 1):.2g} | "
            f"{c['overlap_steps'] / c['steps']:.2g} | "
            + " | ".join(_err_cell(k, *e[k]) for k in RESULTS) + " |")
    out += ["", "### EventDriven's cost to a target error", "",
            f"From the base state until S ± {TARGET['S']} and T ± {TARGET['T']:.0%} "
            "(blocking errors, every named error converged).", "",
            "| scene | strain measured | collisions | CPU s | wall s | S | T |",
            "|---|---|---|---|---|---|---|"]
    for r in (r for r in records if r["section"] == "target"):
        v = r["values"]
        out.append(f"| {r['scene']} | {r['strain']:g} | {r['collisions']:.3g} | "
                   f"{r['cpu_s']:.3g} | {r['wall_s']:.3g} | {_pm(*v['S'], 4)} | "
                   f"{_pm(*v['T'], 4)} |")
    out += ["", "### TC model at e = 0.6, area fraction 0.7 (EventDriven)", "",
            "Change of S (absolute) and T (relative) against the plain rule, or where "
            "that collapsed against the smallest contact time.", "",
            "| scene | contact time | strain | collisions / CPU s | S | T | p | nu "
            "| change of S | change of T |", "|---|---|---|---|---|---|---|---|---|---|"]
    tc = [r for r in records if r["section"] == "tc"]
    for r in tc:
        ct = "plain rule" if r["contact_time"] is None else f"{r['contact_time']:g}"
        if r.get("values") is None:
            out.append(f"| {r['scene']} | {ct} | collapsed at strain "
                       f"{r['collapsed_at_strain']:.3g} | | | | | | | |")
            continue
        base = next(b for b in tc if b["scene"] == r["scene"] and b.get("values"))
        d = _errors(r["values"], base["values"])
        change = " | ".join("" if base is r else _err_cell(k, *d[k]) for k in ("S", "T"))
        v = r["values"]
        out.append(f"| {r['scene']} | {ct} | {r['strain']:g} | "
                   f"{r['collisions_per_s']:.3g} | "
                   + " | ".join(_pm(*v[k], 4) for k in ("S", "T", "p", "nu"))
                   + f" | {change} |")
    return "\n".join(out)


def plot(records, path):
    """Speed (strain per CPU second) against |error| of S, T and p: one colour per
    scene, halving solid, fixed step dashed, hollow markers within 3 sigma of the
    reference, EventDriven a star at the error it reaches in the same strain."""
    figure = _matplotlib()
    import matplotlib

    refs = {r["scene"]: r for r in records if r["section"] == "reference"}
    fig = figure(figsize=(14, 4.6))
    axes = fig.subplots(1, 3, sharey=True)
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (ax, name) in enumerate(zip(axes, ("S", "T", "p"))):
        for c, (scene, ref) in enumerate(refs.items()):
            colour = colours[c % len(colours)]
            sweep = [r for r in records if r["section"] == "sweep" and r["scene"] == scene]
            for adaptive, style, marker in ((True, "-", "o"), (False, "--", "s")):
                rs = sorted((r for r in sweep if r["adaptive"] == adaptive),
                            key=lambda r: r["dt"])
                if not rs:
                    continue
                x = [max(abs(r["errors"][name][0]), 1e-5) for r in rs]
                y = [r["speed"] for r in rs]
                label = f"{scene}, {'halving' if adaptive else 'fixed dt'}" if k == 0 else None
                ax.plot(x, y, style, color=colour, label=label)
                for r, xi, yi in zip(rs, x, y):
                    bias = abs(r["errors"][name][0]) > 3.0 * r["errors"][name][1]
                    ax.plot([xi], [yi], marker, color=colour,
                            markerfacecolor=colour if bias else "none")
            strain = sweep[0]["strain"] if sweep else ref["strain"]
            v, e = ref["values"][name]
            err = e * math.sqrt(ref["strain"] / strain)
            ax.plot([err / abs(v) if name in RELATIVE else err], [ref["speed"]], "*",
                    color=colour, markersize=14, markeredgecolor="k",
                    label=f"{scene}, EventDriven" if k == 0 else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        unit = " (relative)" if name in RELATIVE else ""
        ax.set_xlabel(f"|error of {name}|{unit}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("speed: strain per CPU second")
    fig.legend(loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    fig.savefig(path, dpi=110)


def write(records, prefix, command):
    """PREFIX.json, PREFIX.png and the generated part of PREFIX.md."""
    prefix = Path(prefix)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    json_path, png_path, md_path = (prefix.with_suffix(s) for s in (".json", ".png", ".md"))
    json_path.write_text(json.dumps(records, indent=1) + "\n")
    plot(records, png_path)
    generated = "\n".join([MD_BEGIN, "", _md_tables(records, command), "",
                           f"![speed against error]({png_path.name})", "", MD_END])
    text = md_path.read_text() if md_path.exists() else "# Speed against error\n\n"
    if (MD_BEGIN in text) != (MD_END in text):
        raise GranflowError(f"{md_path} has only one of the generated-part markers; "
                            f"restore both lines ({MD_BEGIN!r}, {MD_END!r}) or delete it")
    if MD_BEGIN in text:
        head, rest = text.split(MD_BEGIN, 1)
        text = head + generated + rest.split(MD_END, 1)[1]
    else:
        text = text.rstrip("\n") + "\n\n" + generated + "\n"
    tmp = md_path.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(md_path)
    return md_path, png_path, json_path


def main(args):
    """``granflow bench accuracy [--quick] [--json] [--out PREFIX]``."""
    mode = "quick" if args.quick else "full"

    def emit(r):
        print(json.dumps(r) if args.json else line(r), flush=True)

    records = measure(mode, emit=emit)
    if args.out:
        command = "granflow bench accuracy" + (" --quick" if args.quick else "") + \
            f" --out {args.out}"
        for p in write(records, args.out, command):
            print(f"wrote {p}", flush=True)
    return 0
