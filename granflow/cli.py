"""The ``granflow`` command line.

``granflow run [scene.toml] [flags]``  run a scene (default: the built-in one, 216
    dumbbells, L/D = 1, area fraction 0.5, e = 0.8, Lees-Edwards shear rate 1, strain
    20): equilibrate, measure, print collisions, collisions per second, the mean
    translational and rotational kinetic energy per body and the summary; with
    ``--out`` write the HDF5 run file, with ``--resume`` continue it.
``granflow summary run.h5 [--json]``   every result with its error.
``granflow snapshot run.h5 -o snap.png``  the bodies, to scale, with their images.
``granflow profiles run.h5 -o prof.png``  profiles across the channel (figure 3).
``granflow bench``  speed benchmarks; ``granflow bench accuracy`` speed against error
    of the two integrators (``granflow bench --help``).

Keys and defaults of ``run``: ``granflow.config``. Bad input: one line on stderr and
exit code 2.
"""

import argparse
import json
import math
import os
import sys
import time

from .config import DEFAULTS
from .errors import GranflowError, ParameterError

DEFAULT_SCENE = dict(DEFAULTS)   # the built-in scene (also used by granflow bench)


class _Usage(Exception):
    """An argparse usage error (reported as one line, exit code 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise _Usage(f"{self.prog}: error: {message}")


def _run_arguments(p):
    p.add_argument("scene", nargs="?", help="scene TOML file (docs/scene.toml)")
    p.add_argument("--shape", choices=("disk", "dumbbell"))
    p.add_argument("--aspect", type=float, help="L/D of the dumbbell")
    p.add_argument("--area-fraction", type=float)
    p.add_argument("--restitution", type=float, help="normal restitution e")
    p.add_argument("--shear-rate", type=float, help="0 for a periodic box")
    p.add_argument("--n", type=int, help="number of bodies")
    p.add_argument("--strain", type=float, help="strain to measure (default 20)")
    p.add_argument("--equilibrate", help="'auto' (default) or a strain")
    p.add_argument("--sample-every", type=float, help="strain between samples")
    p.add_argument("--seed", type=int)
    p.add_argument("--out", help="HDF5 run file to write (none by default)")
    p.add_argument("--target-error", help="e.g. S=0.005,T=0.01 (relative for T)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--no-progress", action="store_true", help="no progress line")


def _given(args):
    keys = ("shape", "aspect", "area_fraction", "restitution", "shear_rate", "n",
            "strain", "equilibrate", "sample_every", "seed", "out", "target_error")
    return {k: getattr(args, k) for k in keys if getattr(args, k) is not None}


def _run(args):
    import granflow as gf
    from . import config

    given = config.read_toml(args.scene) if args.scene else {}
    given.update(_given(args))
    cfg = config.merged(given)
    progress = not args.no_progress
    t0 = time.perf_counter()
    if args.resume:
        if not cfg["out"]:
            raise ParameterError("--resume needs --out (or out in the scene file): the "
                                 "run file to continue")
        from .io.read import open_run

        sim = gf.load(cfg["out"]).simulation()
        with open_run(cfg["out"]) as f:
            n, phi = int(f.attrs["n_bodies"]), float(f.attrs["area_fraction"])
        why = config.scene_mismatch(cfg, given, sim.scene, n, phi)
        if why:
            raise ParameterError(f"{cfg['out']} holds a run of another scene: {why}")
        scene = sim.scene
        start = time.perf_counter()
        sim.run(strain=given.get("strain"), target_error=cfg["target_error"],
                progress=progress)
    else:
        scene = config.build_scene(cfg)
        from .run import check_new_file

        check_new_file(cfg["out"])
        state = gf.initial_state(scene, cfg["n"], cfg["area_fraction"], seed=cfg["seed"])
        sim = gf.Simulation(scene, state)
        for record in (False, True):      # loads (or compiles) both loops
            sim.advance(0.0, record=record)
        start = time.perf_counter()
        sim.run(strain=cfg["strain"], equilibrate=cfg["equilibrate"],
                sample_every=cfg["sample_every"], out=cfg["out"],
                target_error=cfg["target_error"], progress=progress)
    wall = time.perf_counter() - start
    results = sim.results
    final = sim.state
    trans, rot = final.kinetic_energy(scene.shape)
    info = results.info
    kind = "dumbbells" if type(scene.shape).rotating else "disks"
    print(f"scene: {final.n} {kind}, {scene.shape.to_dict()}, {scene.rule.to_dict()}, "
          f"{scene.boundary.to_dict()}")
    print(f"start-up (initial state + compiled loop): {start - t0:.2f} s")
    print(f"equilibration: {_equilibration(info)}")
    print(f"measured strain {info['strain']:g} in {info['samples']} samples, stopped by "
          f"{info['stopped_by']}" + ("" if info.get("target_met") is None else
                                     f" (target error met: {info['target_met']})"))
    print(f"collisions: {info['collisions']}")
    print(f"collisions per second: {sim.counters['collisions'] / max(wall, 1e-9):.4g} "
          f"(all collisions of this session, wall {wall:.2f} s with sampling)")
    print(f"mean translational kinetic energy per body (lab frame): {trans / final.n:.6g}")
    print(f"mean rotational kinetic energy per body: {rot / final.n:.6g}")
    print(f"overlapping pairs at the end: {len(gf.testing.find_overlaps(scene, final))}")
    print()
    print(results.table())
    if cfg["out"]:
        print(f"\nwrote {cfg['out']}")
    return 0


def _equilibration(info):
    if info["equilibrate"] != "auto":
        return f"fixed, strain {info['equilibrate_strain']:g}"
    if info["steady"]:
        return (f"auto, steady state detected after strain {info['equilibrate_strain']:g} "
                f"(MSER: steady from strain {info['steady_from']:g})")
    return (f"auto, NO steady state detected within strain {info['equilibrate_strain']:g} "
            "(the cap); measured anyway")


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _summary(args):
    from .io import load

    results = load(args.file)
    if args.json:
        print(json.dumps({k: _json_safe(v) for k, v in results.summary().items()}))
    else:
        print(results.table())
    return 0


def _plot(args):
    from . import plots

    if not os.path.exists(os.path.dirname(os.path.abspath(args.output))):
        raise ParameterError(f"cannot write {args.output}: its folder does not exist")
    getattr(plots, args.command)(args.file, args.output)
    print(f"wrote {args.output}")
    return 0


def _parser():
    parser = _Parser(prog="granflow", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _run_arguments(sub.add_parser("run", help="run a scene (default: the built-in one)"))
    s = sub.add_parser("summary", help="results of a run file")
    s.add_argument("file")
    s.add_argument("--json", action="store_true", help="one JSON object")
    for name, what in (("snapshot", "snapshot of the bodies"),
                       ("profiles", "profiles across the channel")):
        p = sub.add_parser(name, help=f"{what} (PNG, needs matplotlib)")
        p.add_argument("file")
        p.add_argument("-o", "--output", default=f"{name}.png", help="image file")
    from .bench import add_arguments

    add_arguments(sub.add_parser("bench", help="speed and accuracy benchmarks"))
    return parser


def main(argv=None):
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except _Usage as exc:
        print(exc, file=sys.stderr)
        return 2
    except SystemExit as exc:       # --help
        return int(exc.code or 0)
    commands = {"run": _run, "summary": _summary, "snapshot": _plot, "profiles": _plot}
    try:
        if args.command in commands:
            return commands[args.command](args)
        from .bench import main as bench_main

        return bench_main(args)
    except GranflowError as exc:
        print(f"granflow: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("granflow: interrupted (the run file keeps its last checkpoint)",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
