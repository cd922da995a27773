"""``aeroflex explore``."""

from __future__ import annotations

import argparse

from .options import (
    CLIError,
    parameters_from,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    import matplotlib.pyplot as plt

    from ..core.io import check_output
    from ..reporting.explore import Explorer

    params = parameters_from(args)
    check_output(args.save_to, "--save-to")
    if plt.get_backend().lower() == "agg":
        raise CLIError(
            "no interactive matplotlib backend (no display); run it on a desktop or in Jupyter with ipympl"
        )
    explorer = Explorer(params, args.order, args.save_to)
    plt.show()
    print(f"explorer closed; Save writes {explorer.save_to}")


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(sub, "explore", "interactive root-locus explorer with sliders", run)
    p.add_argument(
        "--save-to", default="explore.toml", metavar="FILE.toml", help="where Save writes the parameters"
    )
