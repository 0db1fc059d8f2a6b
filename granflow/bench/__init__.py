"""``granflow bench``: the benchmarks, one module per suite.

- ``speed`` (the default suite): collisions per second per case, against the C
  yardstick with ``--compare-c`` (``granflow.bench.speed``);
- ``accuracy``: speed against error of Retrospective against EventDriven
  (``granflow.bench.accuracy``, docs/accuracy.md);
- ``growth``: the cost per collision at N = 1e6 over N = 1e3, timed in alternation in
  one process (``granflow.bench.growth``).

``granflow.bench.engine`` holds the scripts that measure one engine detail each
(``python -m granflow.bench.engine.prefetch_cost``, ...), cited in docs/performance.md.
"""

from ..errors import GranflowError
from . import accuracy, growth, speed


def add_arguments(parser):
    """Register the flags of every suite on an argparse parser."""
    parser.add_argument("suite", nargs="?", choices=("speed", "accuracy", "growth"),
                        default="speed",
                        help="speed (default): collisions per second against the C "
                             "yardstick; accuracy: Retrospective against EventDriven "
                             "(docs/accuracy.md); growth: cost per collision at N = 1e6 "
                             "over N = 1e3, timed in alternation in one process")
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--quick", action="store_true",
                        help=f"speed: only N <= {speed.QUICK_MAX_N} cases (under two "
                             "minutes); accuracy: 2 scenes, 2 steps (under 10 minutes); "
                             "growth: N = 1e3 -> 1e5, 4 rounds")
    accuracy.add_arguments(parser)
    parser.add_argument("--compare-c", action="store_true",
                        help="also run the C yardstick (../shared/yardstick from the "
                             "repository root, or $GRANFLOW_YARDSTICK) and print granflow/C")
    parser.add_argument("--case", action="append", metavar="NAME",
                        help="run only this case (repeatable); names: "
                             + ", ".join(c["case"] for c in speed.CASES))
    parser.add_argument("--seconds", type=float, default=None,
                        help=f"wall time of each timed run (default "
                             f"{speed.TIMED_S['full']:g}, {speed.TIMED_S['quick']:g} with "
                             "--quick)")


def main(args):
    """Run the chosen suite (``args.suite``) with its flags; refuse flags of another."""
    if args.suite == "accuracy":
        if args.compare_c or args.case or args.seconds is not None:
            raise GranflowError("--compare-c, --case and --seconds belong to the speed "
                                "bench; granflow bench accuracy takes --quick, --json, --out")
        return accuracy.main(args)
    if args.suite == "growth":
        if args.case or args.seconds is not None or args.out:
            raise GranflowError("--case, --seconds and --out do not apply to granflow bench "
                                "growth; it takes --quick, --json, --compare-c")
        return growth.main(args)
    return speed.main(args)
