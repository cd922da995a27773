"""``aeroflex report``."""

from __future__ import annotations

import argparse

from .options import (
    parameters_from,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    params = parameters_from(args)  # bad input is refused before the analyses load
    from ..report import check_report_folder, run_report
    from ..reporting.page import ReportConfig

    folder = check_report_folder(args.out, "--out")
    run_report(ReportConfig(params, args.order, args.quick), folder, only=args.only, progress=not args.quiet)
    print(f"wrote {folder / 'index.md'}")


STUDY_NAMES = (
    "simulation",
    "spectrum",
    "loci",
    "flutter",
    "margins",
    "certificate",
    "gain_design",
    "unsteady",
    "doublet_lattice",
    "spanwise",
    "gusts",
    "synthesis",
    "flaps",
    "clearance",
)
"""The studies of `aeroflex.studies` (a test checks that the two lists agree; the parser names them
without importing the studies, which import matplotlib)."""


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
