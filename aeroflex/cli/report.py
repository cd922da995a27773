"""``aeroflex report``."""

from __future__ import annotations

import argparse

from ..report import STUDY_NAMES, check_report_folder, run_report
from ..reporting.config import ReportConfig
from .options import (
    parameters_from,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    params = parameters_from(args)
    folder = check_report_folder(args.out, "--out")
    run_report(ReportConfig(params, args.order, args.quick), folder, only=args.only, progress=not args.quiet)
    print(f"wrote {folder / 'index.md'}")


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(sub, "report", "run the studies and write the report folder", run, flags=("quiet",))
    p.add_argument("--out", default="reports", metavar="DIR", help="report folder (default reports)")
    p.add_argument(
        "--only",
        nargs="+",
        choices=STUDY_NAMES,
        metavar="STUDY",
        help=f"run only these studies ({', '.join(STUDY_NAMES)})",
    )
    p.add_argument("--quick", action="store_true", help="coarser grids, for a fast look")
