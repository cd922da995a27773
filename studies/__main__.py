"""``python -m aeroflex.studies NAME [NAME ...] [report options]``: the same as ``aeroflex report
--only NAME ...``."""

import sys

from aeroflex.cli import STUDY_NAMES, OneLineParser, main


def run(argv: list[str]) -> int:
    """Parse the study names, hand the rest to ``aeroflex report``; returns the exit status."""
    parser = OneLineParser(
        prog="python -m aeroflex.studies",
        description="Run some studies of the aeroflex report: the same as aeroflex report --only NAME ... "
        "(see aeroflex report --help for the other options).",
    )
    parser.add_argument("names", nargs="+", choices=STUDY_NAMES, metavar="NAME", help=", ".join(STUDY_NAMES))
    try:
        known, rest = parser.parse_known_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    return main(["report", "--only", *known.names, *rest])


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
