"""``aeroflex gust``."""

from __future__ import annotations

import argparse

from ..core.choices import GUST_PROFILES, TURBULENCE_SPECTRA
from ..core.io import OutputFiles
from ..loads.cs25 import GRADIENT_RANGE, MAX_ALTITUDE
from ..parameters import Parameters
from .options import (
    CLIError,
    airspeed_from,
    format_table,
    model_from,
    number_in,
    parameters_from,
    print_json,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    from ..loads.discrete import gust_history, tuned_gust
    from ..loads.turbulence import turbulence

    _gust_checks(args)
    params = parameters_from(args)
    airspeed = airspeed_from(args, params)
    common = dict(
        airspeed=airspeed,
        altitude=args.altitude,
        flight_profile_factor=args.flight_profile_factor,
        closed_loop=not args.open_loop,
    )
    with OutputFiles() as out:
        csv = out.add(args.csv, "--csv") if args.csv is not None else None
        model = model_from(args, params)
        if args.profile == "turbulence":
            result = turbulence(
                model,
                spectrum=args.spectrum or "von-karman",
                intensity=args.amplitude,
                exact=args.exact_aerodynamics,
                **common,
            )
            table = result.psd_frame()
        elif args.profile == "tuned":
            result = tuned_gust(
                model, amplitude=args.amplitude, duration=args.duration, time_step=args.time_step, **common
            )
            table = result.history.to_frame()
        else:
            gradient = 107.0 if args.gradient is None else args.gradient
            result = gust_history(
                model,
                args.profile,
                gradient=gradient,
                amplitude=args.amplitude,
                duration=args.duration,
                time_step=args.time_step,
                **common,
            )
            table = result.to_frame()
        data = result.to_dict() | {
            "profile": args.profile,
            "altitude": args.altitude,
            "flight_profile_factor": args.flight_profile_factor,
            "route": "force-summation",
            "parameters": params.values(),
            "assumed": sorted(params.assumed),
        }
        if csv is not None:
            out.write(csv, table.to_csv(index=False))
    if args.json:
        print_json(data)
        return
    _print_gust(args, params, data)


def _gust_checks(args: argparse.Namespace) -> None:
    """Options that belong to some profiles only are refused with the others."""
    if args.gradient is not None and args.profile != "1-cos":
        raise CLIError(
            f"--gradient applies to --profile 1-cos only (the tuned search sweeps it); got --profile {args.profile}"
        )
    if args.exact_aerodynamics and args.profile != "turbulence":
        raise CLIError(
            f"--exact-aerodynamics applies to --profile turbulence only; got --profile {args.profile}"
        )
    if args.spectrum is not None and args.profile != "turbulence":
        raise CLIError(f"--spectrum applies to --profile turbulence only; got --profile {args.profile}")
    if args.profile == "turbulence" and (args.duration is not None or args.time_step is not None):
        raise CLIError(
            "--duration and --time-step apply to time histories; --profile turbulence is statistical"
        )


def _print_gust(args: argparse.Namespace, params: Parameters, data: dict) -> None:
    from ..loads.sampling import SAMPLES_PER_PERIOD

    c = params.controller
    if not data["closed_loop"]:
        loop = "open loop"
    elif c.k1 or c.k2:
        loop = f"closed loop (PD law k1 = {c.k1:g}, k2 = {c.k2:g})"
    else:
        loop = "no controller in this parameter set (k1 = k2 = 0): open loop"
    where = f"airspeed {data['airspeed']:g} m/s, altitude {data['altitude']:g} m, {loop}"
    if args.profile == "turbulence":
        print(
            f"Continuous turbulence (CS-25.341(b)), {data['spectrum']} spectrum, L = 762 m, "
            f"U_sigma = {data['intensity']:.4g} m/s TAS, {where}; {data['method']}"
        )
        rows = [
            {
                "output": k,
                "A_bar (per m/s)": data["A_bar"][k],
                "N0 (Hz)": data["N0"][k],
                "design load U_sigma A_bar": data["design_load"][k],
            }
            for k in data["A_bar"]
        ]
    else:
        shape = {
            "step": "sharp-edged gust",
            "1-cos": f"1-cosine gust, H = {data['gradient']} m",
            "tuned": "tuned 1-cosine gusts, H = 9 to 107 m (20 gradients)",
        }[args.profile]
        print(f"{shape} (CS-25.341(a)), peak gust velocity {data['amplitude']:.4g} m/s TAS, {where}")
        if args.profile == "tuned":
            rows = [
                {"output": k, "tuned gradient (m)": v["gradient"], "peak": v["peak"]}
                for k, v in data["tuned"].items()
            ]
        else:
            rows = [{"output": k, "peak |value|": v} for k, v in data["peaks"].items()]
    import pandas as pd

    print(format_table(pd.DataFrame(rows), floatfmt=".5g"))
    print("note: loads are increments from level flight (SI: N·m, N, m, rad); root loads by force summation.")
    if "time_step" in data:
        print(
            f"note: time step {data['time_step']:.4g} s, {SAMPLES_PER_PERIOD} samples per period up to "
            f"{data['resolved_frequency']:.4g} "
            "rad/s; faster modes follow the gust quasi-statically (exact for inputs linear between samples)."
        )
    if params.aero.air_density <= 0 and args.profile != "turbulence":
        print("note: the coefficient law has no air density; the gust velocity in EAS is taken as TAS.")
    print(f"note: {params.note()}")


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(
        sub,
        "gust",
        "loads in certification gusts and turbulence (CS-25.341)",
        run,
        airspeed=True,
        flags=("open-loop", "json", "csv"),
    )
    p.add_argument(
        "--profile",
        choices=GUST_PROFILES,
        default="tuned",
        help="sharp-edged, 1-cosine, tuned 1-cosine search (default) or continuous turbulence",
    )
    p.add_argument(
        "--gradient",
        type=number_in("--gradient", *GRADIENT_RANGE, "m"),
        metavar="H",
        help=f"1-cos gust gradient, {GRADIENT_RANGE[0]:g} to {GRADIENT_RANGE[1]:g} m (default {GRADIENT_RANGE[1]:g})",
    )
    p.add_argument(
        "--amplitude",
        type=number_in("--amplitude", -1e12, 1e12, "m/s"),
        metavar="W",
        help="peak gust velocity, m/s TAS (turbulence: U_sigma); default the CS-25 design value",
    )
    p.add_argument(
        "--altitude",
        type=number_in("--altitude", 0.0, MAX_ALTITUDE, "m"),
        default=0.0,
        metavar="h",
        help=f"altitude of the gust definitions, 0 to {MAX_ALTITUDE:g} m (default 0)",
    )
    p.add_argument(
        "--flight-profile-factor",
        type=number_in("--flight-profile-factor", 1e-6, 1.0, ""),
        default=1.0,
        metavar="F_g",
        help="flight profile alleviation factor F_g, (0, 1] (default 1)",
    )
    p.add_argument(
        "--duration",
        type=number_in("--duration", 1e-6, 1e6, "s"),
        metavar="T",
        help="length of the time history, s",
    )
    p.add_argument(
        "--time-step",
        type=number_in("--time-step", 1e-9, 1e3, "s"),
        metavar="DT",
        help="sample interval, s (default from the modes and the gust)",
    )
    p.add_argument("--spectrum", choices=TURBULENCE_SPECTRA, help="turbulence spectrum (default von-karman)")
    p.add_argument(
        "--exact-aerodynamics",
        action="store_true",
        help="turbulence: integrate with Theodorsen's C(k) and Sears' function instead of the lag states",
    )
