"""``aeroflex robust``."""

from __future__ import annotations

import argparse

from ..core.limits import MAX_QMC_SAMPLES, MAX_REPLICATES
from ..parameters import Parameters
from .options import (
    altitude_data,
    altitude_lines,
    at_altitude,
    format_table,
    integer,
    model_from,
    parameters_from,
    print_end_notes,
    print_json,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    params = at_altitude(
        parameters_from(args), args.altitude
    )  # bad input is refused before the analyses load
    from ..core.parallel import executor_from
    from ..design.robust import robustness
    from ..design.uncertainty import load_uncertainty

    uncertain = load_uncertainty(params, args.params)
    with executor_from(args.executor, "--executor") as executor:
        result = robustness(
            model_from(args, params),
            uncertain,
            samples=args.samples,
            replicates=args.replicates,
            speed_range=args.speed_range,
            closed_loop=not args.open_loop,
            executor=executor,
            seed=args.seed,
            progress=not args.quiet,
        )
    data = result.to_dict() | altitude_data(args.altitude)
    if args.json:
        print_json(data)
        return
    _print_robust(data, params)


def _print_robust(data: dict, params: Parameters) -> None:
    import pandas as pd

    spec = ", ".join(
        f"{u['name']} {'uniform ±' if u['distribution'] == 'uniform' else 'normal σ = '}{u['scale']:.4g} about {u['nominal']:.4g}"
        for u in data["uncertainty"]
    )
    print(
        f"Robust flutter: {data['samples']} quasi-Monte Carlo samples in {data['replicates']} scrambled Sobol' replicates "
        f"of {spec}; first crossing in {data['speed_range'][0]:g} to {data['speed_range'][1]:g} m/s"
    )
    print(format_table(pd.DataFrame(data["summary"]), floatfmt=".5g"))
    for loop, sens in data["sensitivities"].items():
        if "error" in sens:
            print(f"{loop} loop: {sens['error']}")
            continue
        worst = data["worst_case"][loop]
        rows = [
            {
                "parameter": k,
                "dU_F/dp (exact)": v["exact"],
                "finite difference": v["finite_difference"],
                "% per %": v["relative"],
            }
            for k, v in sens.items()
            if k != "speed"
        ]
        print(
            f"{loop} loop at nominal: {sens['speed']:.6g} m/s; worst case in the box {worst['speed']:.6g} m/s at "
            + ", ".join(
                f"{k} = {v:.4g}" for k, v in worst["parameters"].items() if k not in worst["no_influence"]
            )
            + (f" ({', '.join(worst['no_influence'])}: no influence)" if worst["no_influence"] else "")
        )
        print(format_table(pd.DataFrame(rows), floatfmt=".5g"))
    print(
        f"note: mean with its 95 % confidence interval over the replicates; solves per sample {data['solves_per_sample']:.1f}."
    )
    print_end_notes(params, altitude_lines(data))


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(
        sub,
        "robust",
        "flutter speed under parameter uncertainty: quasi-Monte Carlo, sensitivities, worst case",
        run,
        flags=("open-loop", "json", "quiet", "speed-range", "altitude"),
    )
    p.add_argument(
        "--samples",
        type=integer("--samples", MAX_QMC_SAMPLES),
        default=256,
        help=f"QMC samples, up to {MAX_QMC_SAMPLES} (default 256)",
    )
    p.add_argument(
        "--replicates",
        type=integer("--replicates", MAX_REPLICATES),
        default=8,
        help="scrambled replicates (default 8)",
    )
    p.add_argument(
        "--seed",
        type=integer("--seed", lower=0),
        default=0,
        help="seed of the scrambling, >= 0 (default 0)",
    )
    p.add_argument(
        "--executor", metavar="processes|dask://host:port", help="where to run the samples (default here)"
    )
