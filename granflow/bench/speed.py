"""``granflow bench`` (speed): speed benchmarks of the event-driven engine.

One line per case (``--json``: one JSON object per line). Cases: elastic disks in a
periodic box at area fraction 0.5, N = 1e3 ... 1e6; disks with e = 0.8 under
Lees-Edwards shear (rate 1), N = 1e3, 1e4; dumbbells L/D = 1 with e = 0.8 under shear,
N = 1e3, 1e4, and L/D = 0.5 at N = 1e4; and the default scene of ``granflow run``. ``--quick`` keeps N <= 1e4.

Every measurement runs in its own child process (``python -c``), so timings and the
peak memory (VmHWM of the child) belong to that case alone:

- cold start (``compile_s``), once per scene type: process start (before ``import
  granflow``) to ready (initial state built, ``Simulation`` made, ``advance(0.0)``
  done) with a fresh, empty ``GRANFLOW_CACHE_DIR``;
- cached start (``cached_start_s``), per case: the same with that now-warm cache dir;
- timed run, per case, with the same warm cache dir: ``EQUILIBRATION_TIME`` untimed,
  then ``advance(dt, record=False)`` in chunks of about CHUNK_WALL_S until
  ``--seconds`` of wall time have been spent inside ``advance``; collisions / that wall
  time is ``collisions_per_s``.
  For elastic periodic disks the relative energy drift over the timed run is reported,
  and the virial compressibility Z from a separate, shorter recorded segment, next to
  Henderson's equation of state.

``--compare-c`` runs the C yardstick (``yardstick()``: where it is looked for is in
docs/performance.md, "Commands") right after each case: the matching disk case, or for
dumbbells the elastic periodic disks at the same N and area fraction (the dumbbell
target is stated against those, docs/performance.md, "Targets"), and reports
granflow / C; where that C case is periodic, also granflow / the yardstick's
neighbour-list code (``run.sh algo=nl``, periodic boxes only).

``granflow bench accuracy`` is ``granflow.bench.accuracy``; ``granflow bench growth``
(the growth of the cost per collision from N = 1e3 to 1e6, both sizes timed in
alternation in one process) is ``granflow.bench.growth``.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import granflow as gf

from ..config import DEFAULTS as DEFAULT_SCENE
from ..errors import GranflowError

SEED = 1
SHEAR_RATE = 1.0
EQUILIBRATION_TIME = 2.0  # untimed, in time units (strain 2 under shear); see docs
# Timed chunks aim at CHUNK_WALL_S of wall time each, the first sized from the rate of
# the equilibration run: every advance() ends by synchronising all N bodies (about
# 12-19 ms at N = 1e6), which chunks this long keep near 1 % of the timed run.
CHUNK_WALL_S = 1.0
TIMED_S = {"full": 5.0, "quick": 2.0}  # wall time spent in the timed advance calls
C_MIN_COLLISIONS, C_MAX_COLLISIONS = 1_000_000, 10_000_000


def _case(shape, boundary, restitution, n, area_fraction=0.5, aspect=None, name=None):
    """A case description (the identifying keys of its result line)."""
    aspect = (1.0 if shape == "dumbbell" else 0.0) if aspect is None else aspect
    if name is None:
        tag = "disk" if shape == "disk" else f"dumbbell{aspect:g}"
        bc = "periodic" if boundary == "periodic" else "le"
        name = f"{tag}-{bc}-e{restitution:g}-N{n}"
    return {"case": name, "shape": shape, "aspect": aspect, "boundary": boundary,
            "restitution": restitution, "area_fraction": area_fraction, "n": n}


CASES = (
    [_case("disk", "periodic", 1.0, n) for n in (1000, 10_000, 100_000, 1_000_000)]
    + [_case("disk", "lees-edwards", 0.8, n) for n in (1000, 10_000)]
    + [_case("dumbbell", "lees-edwards", 0.8, n) for n in (1000, 10_000)]
    + [_case("dumbbell", "lees-edwards", 0.8, 10_000, aspect=0.5)]
    + [_case("dumbbell", "lees-edwards", DEFAULT_SCENE["restitution"], DEFAULT_SCENE["n"],
             DEFAULT_SCENE["area_fraction"], DEFAULT_SCENE["aspect"], "default-scene")]
)
QUICK_MAX_N = 10_000

# The child process: the clock starts before granflow is imported.
_CHILD = ("import time; t0 = time.perf_counter()\n"
          "import json, sys\n"
          "from granflow.bench.speed import child\n"
          "print(json.dumps(child(t0, json.loads(sys.argv[1]), sys.argv[2], "
          "float(sys.argv[3]))))\n")


# ---------------------------------------------------------------- child process side


def _scene(gf, spec):
    """The granflow Scene of a case."""
    shape = gf.Disk() if spec["shape"] == "disk" else gf.FusedDisks.dumbbell(spec["aspect"])
    boundary = gf.Periodic() if spec["boundary"] == "periodic" \
        else gf.LeesEdwards(shear_rate=SHEAR_RATE)
    return gf.Scene(shape, gf.NormalRestitution(spec["restitution"]), boundary)


def _peak_memory_mb():
    """VmHWM (peak resident memory) of this process, in MB."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    raise GranflowError("no VmHWM line in /proc/self/status (bench needs Linux)")


def _kinetic_energy(sim):
    """Total (translational + rotational) kinetic energy of the current state."""
    return sum(sim.state.kinetic_energy(sim.scene.shape))


def _advance_for(sim, seconds, record, first_chunk, on_log=None):
    """Advance in chunks until ``seconds`` of wall time were spent in ``advance``.

    The first chunk is ``first_chunk`` time units; each next one is scaled (by 1/2 to 2)
    to take about CHUNK_WALL_S. Returns (wall time inside advance, simulated time);
    each log goes to ``on_log``.
    """
    dt, wall, sim_time = first_chunk, 0.0, 0.0
    while wall < seconds:
        start = time.perf_counter()
        log = sim.advance(dt, record=record)
        spent = time.perf_counter() - start
        wall += spent
        sim_time += dt
        if on_log is not None:
            on_log(log)
        dt *= min(2.0, max(0.5, CHUNK_WALL_S / max(spent, 1e-9)))
    return wall, sim_time


def cpu_us_per_collision(sim, duration):
    """Advance ``sim`` by ``duration`` (``record=False``) and return the CPU time it took
    per collision, in microseconds: what the A/B scripts in granflow/bench/engine/ compare (CPU
    time, since other jobs on a shared machine disturb wall time more)."""
    collisions = sim.counters["collisions"]
    start = time.process_time()
    sim.advance(duration, record=False)
    spent = time.process_time() - start
    return spent / max(1, sim.counters["collisions"] - collisions) * 1e6


def _virial_z(sim, seconds, first_chunk):
    """Z = 1 + sum(separation . impulse) / (2 N T t) over a recorded segment (2D)."""
    n = sim.state.n
    temperature = _kinetic_energy(sim) / n  # 2D, m = 1, zero total momentum
    sim.advance(0.0, record=True)  # loads (or compiles) the recording loop, untimed
    total = [0.0, 0]

    def accumulate(log):
        total[0] += float((log.separation * log.impulse).sum())
        total[1] += len(log)

    _, duration = _advance_for(sim, seconds, True, first_chunk, on_log=accumulate)
    return 1.0 + total[0] / (2.0 * n * temperature * duration), total[1]


def child(t0, spec, mode, seconds):
    """Body of a child process (``mode`` "start" or "timed"); returns a JSON-able dict.

    ``t0``: perf_counter taken before ``import granflow``. "start" stops when the
    simulation is ready; "timed" then equilibrates, times ``seconds`` of ``advance``
    and, for elastic periodic cases, measures energy drift and the virial Z.
    """
    scene = _scene(gf, spec)
    state = gf.initial_state(scene, spec["n"], spec["area_fraction"], seed=SEED)
    sim = gf.Simulation(scene, state)
    sim.advance(0.0, record=False)
    out = {"ready_s": time.perf_counter() - t0}
    if mode == "start":
        return out
    start = time.perf_counter()
    sim.advance(EQUILIBRATION_TIME, record=False)
    # simulated time per CHUNK_WALL_S at the equilibration's rate
    first_chunk = EQUILIBRATION_TIME * CHUNK_WALL_S / (time.perf_counter() - start)
    elastic_periodic = spec["boundary"] == "periodic" and spec["restitution"] == 1.0
    energy0 = _kinetic_energy(sim) if elastic_periodic else None
    before = sim.counters
    wall, sim_time = _advance_for(sim, seconds, False, first_chunk)
    after = sim.counters
    out["peak_memory_mb"] = _peak_memory_mb()
    out.update(wall_s=wall, sim_time=sim_time,
               **{key: after[key] - before[key] for key in after})
    if elastic_periodic:
        out["energy_drift"] = _kinetic_energy(sim) / energy0 - 1.0
        out["Z"], out["Z_collisions"] = _virial_z(sim, 0.5 * seconds, first_chunk)
        eta = spec["area_fraction"]
        out["Z_henderson"] = (1.0 + eta ** 2 / 8.0) / (1.0 - eta) ** 2
    return out


# --------------------------------------------------------------- parent process side

def _run_child(spec, mode, seconds, cache_dir):
    """Run ``child`` in a new Python process with GRANFLOW_CACHE_DIR=cache_dir."""
    env = dict(os.environ, GRANFLOW_CACHE_DIR=str(cache_dir))
    proc = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec), mode,
                           repr(seconds)], env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines() or ["(no output)"]
        raise GranflowError(f"bench case {spec['case']} ({mode}) failed in its child "
                            f"process: {lines[-1]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _cache_files(cache_dir):
    """(path, size) of every file under cache_dir: changes when a child compiles."""
    return {(p, p.stat().st_size) for p in Path(cache_dir).rglob("*") if p.is_file()}


def _cached_start(spec, cache_dir, attempts=3):
    """cached_start_s; repeated if the child wrote to the cache (sources changed)."""
    for _ in range(attempts):
        files = _cache_files(cache_dir)
        ready = _run_child(spec, "start", 0.0, cache_dir)["ready_s"]
        if _cache_files(cache_dir) == files:
            return ready, False
    return ready, True


def yardstick():
    """Path of the C yardstick's run.sh; GranflowError (exit 2) if it is missing."""
    configured = os.environ.get("GRANFLOW_YARDSTICK")
    if configured:
        path = Path(configured)
        where = "$GRANFLOW_YARDSTICK"
    else:
        path = Path(__file__).resolve().parents[2].parent / "shared" / "yardstick"
        where = "../shared/yardstick relative to the repository root"
    script = path / "run.sh" if path.is_dir() else path
    if not script.is_file():
        raise GranflowError(f"C yardstick not found at {script} ({where}); set "
                            "GRANFLOW_YARDSTICK to its folder or run.sh, or drop --compare-c")
    return script


def _run_c(script, n, area_fraction, restitution, boundary, collisions, algo="cells"):
    """The C yardstick's JSON result for one disk case, timing about ``collisions``;
    ``algo`` "cells" (edmd.c) or "nl" (edmd_nl.c, the neighbour-list code: periodic
    boxes only)."""
    bc = "periodic" if boundary == "periodic" else "le"
    coll = int(min(max(collisions, C_MIN_COLLISIONS), C_MAX_COLLISIONS))
    argv = ["bash", str(script), f"N={n}", f"phi={area_fraction}", f"e={restitution}",
            f"bc={bc}", f"coll={coll}", f"seed={SEED}"] + (["algo=nl"] if algo == "nl"
                                                           else [])
    proc = subprocess.run(argv, capture_output=True, text=True)
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        err = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise GranflowError(f"C yardstick failed ({' '.join(argv[1:])}): {err}")
    return json.loads(lines[-1])


def _compare_c(script, spec, result):
    """Keys c_*: the matching C disk case, or C periodic elastic disks for dumbbells;
    for a periodic C case also c_nl_* and ratio_to_c_nl, the neighbour-list code's."""
    if spec["shape"] == "disk":
        e, boundary = spec["restitution"], spec["boundary"]
    else:
        e, boundary = 1.0, "periodic"
    c = _run_c(script, spec["n"], spec["area_fraction"], e, boundary, result["collisions"])
    out = {"c_case": f"disks {boundary} e={e:g} N={spec['n']} phi={spec['area_fraction']:g}",
           "c_collisions_per_s": c["coll_per_s"],
           "c_events_per_collision": c["events"] / c["collisions"],
           "ratio_to_c": result["collisions_per_s"] / c["coll_per_s"]}
    if boundary == "periodic":
        nl = _run_c(script, spec["n"], spec["area_fraction"], e, boundary,
                    result["collisions"], algo="nl")
        out.update(c_nl_collisions_per_s=nl["coll_per_s"],
                   ratio_to_c_nl=result["collisions_per_s"] / nl["coll_per_s"])
    return out


def _select(args):
    """The cases asked for by --quick and --case."""
    cases = [c for c in CASES if not args.quick or c["n"] <= QUICK_MAX_N]
    if args.case:
        names = {c["case"] for c in CASES}
        unknown = [name for name in args.case if name not in names]
        if unknown:
            raise GranflowError(f"unknown bench case {unknown[0]!r}; cases: "
                                + ", ".join(sorted(names)))
        cases = [c for c in cases if c["case"] in args.case]
        if not cases:
            raise GranflowError("no case left: --quick drops the N > 1e4 cases")
    return cases


def _line(r):
    """The text line of one result."""
    text = (f"{r['case']:<24} {r['collisions_per_s']:9.3g} coll/s  "
            f"{r['events_per_collision']:.2f} events/coll  "
            f"{r['collisions']:.3g} coll in {r['wall_s']:.1f} s  "
            f"peak {r['peak_memory_mb']:.0f} MB "
            f"({r['memory_per_particle_kb']:.3g} KB/particle)  "
            f"compile {r['compile_s']:.1f} s  cached start {r['cached_start_s']:.2f} s")
    if "energy_drift" in r:
        text += (f"  energy drift {r['energy_drift']:.1e}  Z {r['Z']:.4f} "
                 f"(Henderson {r['Z_henderson']:.4f})")
    if "ratio_to_c" in r:
        text += (f"  C [{r['c_case']}] {r['c_collisions_per_s']:.3g} coll/s: "
                 f"ratio {r['ratio_to_c']:.3f}")
    if "ratio_to_c_nl" in r:
        text += (f", neighbour-list C {r['c_nl_collisions_per_s']:.3g} coll/s: "
                 f"ratio {r['ratio_to_c_nl']:.3f}")
    return text


def _scene_type(spec):
    """Cases of one scene type share one compiled loop (and one cache dir)."""
    return spec["shape"], spec["aspect"], spec["boundary"], spec["restitution"] < 1.0


def _measure(spec, seconds, cache_dir, compile_s):
    """The result dict of one case: cached start and timed run, in child processes."""
    cached, recompiled = _cached_start(spec, cache_dir)
    timed = _run_child(spec, "timed", seconds, cache_dir)
    del timed["ready_s"]  # start-up is measured on its own, by _cached_start
    n, collisions, wall = spec["n"], timed.pop("collisions"), timed.pop("wall_s")
    peak = timed.pop("peak_memory_mb")
    result = dict(spec, collisions=collisions, wall_s=wall,
                  collisions_per_s=collisions / wall, peak_memory_mb=peak,
                  compile_s=compile_s, cached_start_s=cached,
                  events_per_collision=timed["events"] / max(collisions, 1),
                  memory_per_particle_kb=peak * 1024.0 / n)
    if recompiled:
        result["cached_start_recompiled"] = True  # granflow's sources kept changing
    result.update(timed)
    return result


def main(args):
    """Run the selected cases; one line (or JSON object) per case on stdout."""
    if args.out:
        raise GranflowError("--out belongs to granflow bench accuracy")
    if args.seconds is not None and not (math.isfinite(args.seconds) and args.seconds > 0):
        raise GranflowError(f"--seconds must be > 0, got {args.seconds!r}")
    seconds = args.seconds or TIMED_S["quick" if args.quick else "full"]
    cases = _select(args)
    script = yardstick() if args.compare_c else None
    compile_s, cache_dirs = {}, {}
    with tempfile.TemporaryDirectory(prefix="granflow-bench-") as root:
        for spec in cases:
            kind = _scene_type(spec)
            if kind not in compile_s:  # cold start: a fresh, empty cache dir per scene type
                cache_dirs[kind] = Path(root) / f"cache{len(cache_dirs)}"
                compile_s[kind] = _run_child(spec, "start", 0.0, cache_dirs[kind])["ready_s"]
            result = _measure(spec, seconds, cache_dirs[kind], compile_s[kind])
            if script is not None:
                result.update(_compare_c(script, spec, result))
            print(json.dumps(result) if args.json else _line(result), flush=True)
    return 0
