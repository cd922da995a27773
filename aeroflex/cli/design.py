"""``aeroflex design``."""

from __future__ import annotations

import argparse

from ..core.choices import SYNTHESIS_METHODS
from ..core.io import OutputFiles
from ..structure.basis import MAX_ORDER
from .options import (
    CLIError,
    airspeed_from,
    format_table,
    integer,
    model_from,
    number_in,
    parameters_from,
    print_json,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    from ..design.synthesis import Weights, design, disk_margin, spillover

    params = parameters_from(args)
    airspeed = airspeed_from(args, params)
    weights = Weights(args.effort_force, args.effort_moment, args.sensor_noise)
    with OutputFiles() as out:
        target = None
        if args.out is not None:
            if not str(args.out).endswith((".toml", ".npz")):
                raise CLIError(f"--out = {args.out!r}: must name a .toml or .npz file")
            target = out.add(args.out, "--out")
        result = design(
            params, args.method, modes=args.modes, order=args.order, airspeed=airspeed, weights=weights
        )
        spill = spillover(result)
        full = model_from(args, params)
        data = result.to_dict() | {
            "reduced_abscissa": result.reduced_abscissa(),
            "disk_margin": disk_margin(full, result.controller, airspeed),
            "spillover": [s.to_dict() for s in spill],
            "parameters": params.values(),
            "assumed": sorted(params.assumed),
        }
        if target is not None:
            out.write(target, result.npz() if str(target).endswith(".npz") else result.toml())
    if args.json:
        print_json(data)
        return
    import pandas as pd

    print(
        f"{args.method} design on {result.modes} in-vacuo mode(s) at {airspeed:g} m/s: controller of order "
        f"{result.order}; reduced closed-loop abscissa {data['reduced_abscissa']:.6g} 1/s; disk margin at the plant "
        f"input {data['disk_margin']:.4g}"
    )
    rows = [
        {
            "full model": s.model,
            "open abscissa (1/s)": s.open_abscissa,
            "closed abscissa (1/s)": s.abscissa,
            "verdict": s.verdict,
            "residual modes losing damping": ", ".join(s.residual_losing_damping) or "-",
        }
        for s in spill
    ]
    print(format_table(pd.DataFrame(rows), floatfmt=".5g"))
    if target is not None:
        print(f"wrote {args.out}")
    print(f"note: {params.note()}")


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(
        sub,
        "design",
        "controller synthesis on a modal reduction, with its spillover on full models",
        run,
        airspeed=True,
        flags=("json",),
    )
    p.add_argument("--method", choices=SYNTHESIS_METHODS, required=True, help="synthesis method")
    p.add_argument(
        "--modes",
        type=integer("--modes", 2 * MAX_ORDER),
        default=2,
        help="in-vacuo modes r of the design model (default 2)",
    )
    p.add_argument("--out", metavar="FILE.toml|FILE.npz", help="write the controller")
    p.add_argument(
        "--effort-force",
        type=number_in("--effort-force", 1e-9, 1e12, "N"),
        default=1e3,
        metavar="L0",
        help="effort scale L0, N (default 1000)",
    )
    p.add_argument(
        "--effort-moment",
        type=number_in("--effort-moment", 1e-9, 1e12, "N·m"),
        default=5e2,
        metavar="M0",
        help="effort scale M0, N·m (default 500)",
    )
    p.add_argument(
        "--sensor-noise",
        type=number_in("--sensor-noise", 1e-9, 1e12, ""),
        default=1e-2,
        help="sensor noise relative to the tip response (default 0.01)",
    )
