"""``granflow bench``: speed benchmarks (placeholder wiring; cases added next)."""


def add_arguments(parser):
    """Register the bench flags on an argparse parser."""
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--quick", action="store_true", help="only N <= 1e4 cases")
    parser.add_argument("--compare-c", action="store_true",
                        help="also run the C yardstick on the disk cases")


def main(args):
    raise NotImplementedError
