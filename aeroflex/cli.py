"""The ``aeroflex`` command line: thin subcommands over the Python API.

The contract others script against (README, "Command line"): valid input exits 0; bad input prints
one line on stderr naming the option or parameter, its value and what is allowed, and exits 2 with
no traceback; every ``--json`` is strict JSON (``null`` for infinite or undefined numbers); every
output file is checked before the work starts and written only when the command succeeds, so a
failed run leaves existing files as they were. Heavy modules (numpy's linear algebra, python-control,
matplotlib) are imported only after the environment has been checked.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib
import math
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence

import numpy as np

from . import __version__
from .core.errors import ParameterError, one_line
from .core.io import OutputFiles, strict_json
from .parameters import MAX_SPEED_RATIO, Parameters, check_range, load_toml, parse_value, preset
from .structure.basis import DEFAULT_ORDER, MAX_ORDER

__all__ = ["main", "CLIError", "OneLineParser", "build_parser"]

DRAWING_COMMANDS = ("explore",)
"""Subcommands that open a window and so need the matplotlib backend the environment names; the
others draw, if at all, into files with the Agg backend."""


class CLIError(ParameterError):
    """Bad command-line input: printed as one line, exit status 2."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2 (every command line
    of aeroflex uses it)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _number(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be finite")
    return value


def _integer(name: str, upper: int | None = None, lower: int = 1) -> Callable[[str], int]:
    """Parser of an integer from `lower` (default 1) to `upper` (default unbounded)."""
    allowed = f"an integer from {lower} to {upper}" if upper else f"an integer >= {lower}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be {allowed}") from None
        if value < lower or (upper is not None and value > upper):
            raise argparse.ArgumentTypeError(f"{name} = {value}: must be {allowed}")
        return value

    return parse


def _at_least(name: str, lower: float) -> Callable[[str], float]:
    """Parser of a finite number >= `lower`."""

    def parse(text: str) -> float:
        value = _number(name, text)
        if value < lower:
            raise argparse.ArgumentTypeError(f"{name} = {text}: must be a finite number >= {lower:g}")
        return value

    return parse


def _number_in(name: str, lower: float, upper: float, unit: str) -> Callable[[str], float]:
    """Parser of a finite number in ``[lower, upper]``."""
    units = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        value = _number(name, text)
        if not lower <= value <= upper:
            raise argparse.ArgumentTypeError(f"{name} = {text}: must lie from {lower:g} to {upper:g}{units}")
        return value

    return parse


def _non_negative(name: str) -> Callable[[str], float]:
    return _at_least(name, 0.0)


def _range(name: str, count: bool) -> Callable[[str], tuple]:
    """Parser of ``A:B`` (``0 <= A < B``) or, with `count`, ``A:B:N`` (N >= 2 points)."""
    shape = "A:B:N" if count else "A:B"

    def parse(text: str) -> tuple:
        parts = text.split(":")
        try:
            if len(parts) != (3 if count else 2):
                raise ValueError
            lo, hi = float(parts[0]), float(parts[1])
            n = int(parts[2]) if count else None
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: expected {shape} with numbers") from None
        try:
            check_range(name, lo, hi)
        except ParameterError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: need 0 <= A < B, finite") from None
        if count and n < 2:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: need N >= 2 points")
        return (lo, hi, n) if count else (lo, hi)

    return parse


def add_model_options(parser: argparse.ArgumentParser) -> None:
    """The options every subcommand shares: parameter source, overrides and basis order."""
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--preset", default="paper", help="parameter preset: paper or goland (default paper)")
    source.add_argument("--params", metavar="FILE.toml", help="parameter file (TOML)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override one parameter by name (repeatable)",
    )
    parser.add_argument(
        "--order",
        type=_integer("--order", MAX_ORDER),
        default=DEFAULT_ORDER,
        help=f"basis functions per field, 1 to {MAX_ORDER} (default {DEFAULT_ORDER})",
    )


def add_airspeed_options(parser: argparse.ArgumentParser) -> None:
    """``--airspeed U`` or ``--speed-ratio S`` (default: the reference airspeed)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--airspeed", type=_non_negative("--airspeed"), metavar="U", help="airspeed, m/s (default U_ref)"
    )
    group.add_argument(
        "--speed-ratio", type=_non_negative("--speed-ratio"), metavar="S", help="airspeed as a ratio of U_ref"
    )


def parameters_from(args: argparse.Namespace) -> Parameters:
    """The parameter set the options name, with the ``--set`` overrides applied."""
    params = load_toml(args.params) if args.params is not None else preset(args.preset)
    overrides: dict[str, float] = {}
    for item in args.overrides:
        name, sep, text = item.partition("=")
        if not sep:
            raise CLIError(f"--set {item!r}: expected NAME=VALUE")
        overrides[name.strip()] = parse_value(name.strip(), text)
    return params.replace(**overrides)


def airspeed_from(args: argparse.Namespace, params: Parameters) -> float:
    """Airspeed in m/s from ``--airspeed`` or ``--speed-ratio`` (default U_ref), checked."""
    u_ref = params.aero.U_ref
    if args.speed_ratio is not None:
        if args.speed_ratio > MAX_SPEED_RATIO:
            raise CLIError(f"--speed-ratio = {args.speed_ratio:g}: must be at most {MAX_SPEED_RATIO:g}")
        return args.speed_ratio * u_ref
    if args.airspeed is not None and args.airspeed > MAX_SPEED_RATIO * u_ref:
        raise CLIError(
            f"--airspeed = {args.airspeed:g} m/s: must be at most {MAX_SPEED_RATIO:g} U_ref "
            f"= {MAX_SPEED_RATIO * u_ref:g} m/s"
        )
    return u_ref if args.airspeed is None else args.airspeed


def _model(args: argparse.Namespace, params: Parameters):
    from .model import Model

    return Model.build(params, args.order)


def _print_json(data) -> None:
    print(strict_json(data))


def _table(frame, index: bool = False, floatfmt: str = ".6g", **rename) -> str:
    from tabulate import tabulate

    return tabulate(frame.rename(columns=rename), headers="keys", showindex=index, floatfmt=floatfmt)


def _cmd_spectrum(args: argparse.Namespace) -> None:
    from .analysis.spectrum import ACCUMULATION_NOTE, kelvin_voigt_cutoff, spectrum_of

    params = parameters_from(args)
    airspeed = airspeed_from(args, params)
    spec = spectrum_of(_model(args, params), airspeed, closed_loop=not args.open_loop)
    shown = spec.to_frame().head(args.count)
    if args.json:
        _print_json(
            {
                "eigenvalues": [
                    {"real": float(r) + 0.0, "imag": float(i) + 0.0} for r, i in zip(shown.real, shown.imag)
                ],
                "spectral_abscissa": spec.spectral_abscissa,
                "order": spec.order,
                "airspeed": airspeed,
                "closed_loop": spec.closed_loop,
                "parameters": params.values(),
                "assumed": sorted(params.assumed),
            }
        )
        return
    loop = "closed loop (paper's PD law)" if spec.closed_loop else "open loop"
    print(
        f"Spectrum, {loop}, airspeed {airspeed:g} m/s (s = {params.speed_ratio(airspeed):g}), "
        f"integrated-Legendre basis, N = {spec.order} per field ({spec.eigenvalues.size} states)"
    )
    headers = {"real": "Re (1/s)", "imag": "Im (1/s)", "frequency": "frequency (rad/s)"}
    print(_table(shown, index=True, **headers, damping_ratio="damping ratio"))
    print(f"spectral abscissa: {spec.spectral_abscissa:.9g} 1/s")
    if math.isfinite(kelvin_voigt_cutoff(params)):
        print(f"note: {ACCUMULATION_NOTE} Here -1/(2 eta) = {kelvin_voigt_cutoff(params):g} 1/s.")
    print(f"note: {params.note()}")


def _cmd_locus(args: argparse.Namespace) -> None:
    from .analysis.locus import airspeed_locus, gain_locus
    from .plotting.figures import figure_png

    params = parameters_from(args)
    if args.vary == "airspeed" and (args.airspeed is not None or args.speed_ratio is not None):
        raise CLIError(
            "--airspeed and --speed-ratio apply to gain loci (--vary k1, k2 or ray); give --range A:B"
        )
    if args.vary != "airspeed" and args.open_loop:
        raise CLIError("--open-loop applies to --vary airspeed only")
    with OutputFiles() as out:
        png = out.add(args.out, "--out")
        csv = out.add(args.csv, "--csv") if args.csv is not None else None
        model = _model(args, params)
        if args.vary == "airspeed":
            data = airspeed_locus(model, args.range, closed_loop=not args.open_loop, progress=not args.quiet)
            figure = data.plot().figure
            summary = f"{data.to_frame()['branch'].nunique()} branches over {data.airspeed.size} airspeeds"
        else:
            data = gain_locus(
                model,
                args.vary,
                gain_range=args.range,
                airspeed=airspeed_from(args, params),
                progress=not args.quiet,
            )
            figure = data.plot().figure
            summary = f"{data.loci.shape[1]} branches over {data.gains.size} gains"
        out.write(png, figure_png(figure))
        if csv is not None:
            out.write(csv, data.to_frame().to_csv(index=False))
    print(f"wrote {args.out}" + (f" and {args.csv}" if args.csv else "") + f" ({summary})")
    print(f"note: {params.note()}")


def _cmd_flutter(args: argparse.Namespace) -> None:
    from .analysis.flutter import boundary_table, flutter_boundary

    params = parameters_from(args)
    if (args.k1_grid is None) != (args.k2_grid is None):
        raise CLIError("--k1-grid and --k2-grid go together")
    if args.k1_grid is not None and args.open_loop:
        raise CLIError("--open-loop does not apply to a (k1, k2) grid")
    if args.k1_grid is not None and args.method != "state-space":
        raise CLIError(f"--method {args.method} does not apply to a (k1, k2) grid (closed loop: state-space)")
    with OutputFiles() as out:
        csv = out.add(args.csv, "--csv") if args.csv is not None else None
        model = _model(args, params)
        if args.k1_grid is not None:
            table = boundary_table(
                model,
                np.linspace(*args.k1_grid),
                np.linspace(*args.k2_grid),
                args.speed_range,
                progress=not args.quiet,
            )
            if csv is not None:
                out.write(csv, table.to_csv(index=False))
            if args.json:
                _print_json(table.to_dict(orient="records"))
            else:
                print(_table(table))
                print(f"note: {params.note()}")
            return
        if args.method != "state-space":
            _frequency_domain_flutter(args, params, model, out, csv)
            return
        bnd = flutter_boundary(
            model, args.speed_range, closed_loop=not args.open_loop, progress=not args.quiet
        )
        if csv is not None:
            out.write(csv, bnd.to_frame().to_csv(index=False))
    if args.json:
        _print_json(bnd.to_dict() | {"method": "state-space"})
        return
    loop = "closed loop" if bnd.closed_loop else "open loop"
    lo, hi = bnd.speed_range
    if bnd.speed is None:
        print(f"{loop}, {lo:g} to {hi:g} m/s: {bnd.status}")
    else:
        print(
            f"{loop}, {lo:g} to {hi:g} m/s: {bnd.kind} at {bnd.speed:.10g} m/s "
            f"(s = {bnd.speed_ratio:.10g}), frequency {bnd.frequency:.6g} rad/s, mode {bnd.mode}"
        )
    for w in bnd.windows:
        start = "below range" if w.start is None else f"{w.start:.10g} m/s"
        end = "beyond range" if w.end is None else f"{w.end:.10g} m/s"
        print(f"  unstable window: {w.mode} ({w.kind}) from {start} to {end}")
    print(f"note: {params.note()}")


def _frequency_domain_flutter(args, params: Parameters, model, out: OutputFiles, csv) -> None:
    """``flutter --method pk|k``: the wing without the controller, exact Theodorsen function."""
    from .analysis.pk import k_flutter, pk_flutter

    c = params.controller
    if not args.open_loop and (c.k1 or c.k2):
        raise CLIError(
            f"--method {args.method}: the frequency-domain methods model the wing without the controller; add --open-loop"
        )
    speed_range = args.speed_range or params.default_speed_range()
    lo, hi = speed_range
    if args.method == "pk":
        result = pk_flutter(model, speed_range, progress=not args.quiet)
        data = result.to_dict()
        table = result.to_pandas()
    else:
        data = k_flutter(model, speed_range).to_dict()
        table = None
    data |= {"speed_range": [lo, hi], "closed_loop": False, "method": args.method}
    if csv is not None:
        if table is None:
            raise CLIError(
                "--csv with --method k: the k method's table is not tracked by mode; use --method pk"
            )
        out.write(csv, table.to_csv(index=False))
    if args.json:
        _print_json(data)
        return
    name = {"pk": "p-k method", "k": "k method (damping physical only where it crosses zero)"}[args.method]
    if data["speed"] is None:
        print(f"open loop, {lo:g} to {hi:g} m/s, {name}: no flutter in range")
    else:
        print(
            f"open loop, {lo:g} to {hi:g} m/s, {name}: flutter at {data['speed']:.10g} m/s, frequency {data['frequency']:.6g} rad/s"
        )
    if args.method == "pk":
        print(f"  divergence (static, C = 1) at {data['divergence_speed']:.10g} m/s")
    print(f"note: {params.note()}")


def _cmd_margins(args: argparse.Namespace) -> None:
    from .analysis.margins import margins_table

    params = parameters_from(args)
    if args.speeds is not None:
        airspeeds = np.linspace(*args.speeds)
    else:
        lo, hi, n = args.speed_ratios
        airspeeds = np.linspace(lo, hi, n) * params.aero.U_ref
    with OutputFiles() as out:
        csv = out.add(args.csv, "--csv") if args.csv is not None else None
        table = margins_table(_model(args, params), airspeeds, disk=not args.no_disk, progress=not args.quiet)
        if csv is not None:
            out.write(csv, table.to_csv(index=False))
    if args.markdown:
        print(table.to_markdown(index=False, floatfmt=".5g"))
    else:
        print(_table(table, floatfmt=".5g"))
    print(
        "note: *_wcg is the gain-crossover frequency (phase margin), *_wcp the phase-crossover "
        "frequency (gain margin), rad/s; each loop is broken at the plant input with the other closed."
    )
    print(f"note: {params.note()}")


def _cmd_certify(args: argparse.Namespace) -> None:
    from .certify.certificate import compare

    params = parameters_from(args)
    if (args.eps1 is None) != (args.eps2 is None):
        raise CLIError("--eps1 and --eps2 go together")
    if args.K is not None and not args.computed:
        raise CLIError("--K applies to --computed only")
    result = compare(
        _model(args, params),
        airspeed=airspeed_from(args, params),
        eps1=args.eps1,
        eps2=args.eps2,
        free_eps=args.free_eps,
        speed_range=args.speed_range,
        progress=not args.quiet,
    )
    computed = None
    if args.computed:
        from .certify.lyapunov import computed_certificate

        K = result.certificate.K_E if args.K is None else args.K
        if not math.isfinite(K):
            raise CLIError("--computed: the paper's K_E is infinite here; give --K K")
        computed = computed_certificate(
            _model(args, params),
            K,
            airspeed=airspeed_from(args, params),
            speed_range=result.flutter.speed_range,
        )
    if args.json:
        _print_json(result.to_dict() | (computed.to_dict() if computed else {}))
        return
    cert, const = result.certificate, result.certificate.constants
    verdict = "holds" if cert.holds else f"fails ({', '.join(cert.failed)})"
    print(
        f"Assumption 1 {verdict} at eps1 = {cert.eps1:.6g}, eps2 = {cert.eps2:.6g} 1/s, "
        f"airspeed {cert.airspeed:g} m/s"
    )
    print(
        f"  K_m1 = {const.K_m1:.6g}, K_m2 = {const.K_m2:.6g}, "
        f"eps1* = {const.eps1_star:.6g}, eps2* = {const.eps2_star:.6g}"
    )
    if cert.holds:
        print(
            f"  certified rate Lambda = {cert.rate:.6g} 1/s, K_E = {cert.K_E:.6g}: E(t) <= K_E E(0) exp(-Lambda t)"
        )
        print(
            f"  true energy decay rate -2 s(A_N) = {result.spectral_energy_rate:.6g} 1/s: the certificate is "
            f"{result.conservatism:.4g} times slower"
        )
    lo, hi = result.flutter.speed_range
    flutter_text = "none" if result.flutter.speed is None else f"{result.flutter.speed:.6g} m/s"
    print(
        f"  certified speed {result.certified_speed:.6g} m/s; closed-loop flutter speed in {lo:g}..{hi:g} m/s: {flutter_text}"
    )
    if computed is not None:
        if computed.spectral_energy_rate <= 0:
            print(
                "  best quadratic certificate: none, the model is not asymptotically stable at this airspeed"
            )
        else:
            print(
                f"  best quadratic certificate at K = {computed.K:.6g}: Lambda = {computed.rate:.6g} 1/s "
                f"(front converged at N = {computed.order}); numerical abscissa {computed.numerical_abscissa:.3g} 1/s"
            )
        speed = computed.certified_speed
        shown = f"beyond {lo:g}..{hi:g} m/s" if math.isinf(speed) else f"{speed:.6g} m/s"
        print(f"  computed certified speed at K = {computed.K:.6g}: {shown}")
    if cert.absolute_values_used:
        print("note: some aerodynamic coefficients are negative; the bounds use their absolute values.")
    print(f"note: {params.note()}")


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


def _cmd_gust(args: argparse.Namespace) -> None:
    from .loads.discrete import gust_history, tuned_gust
    from .loads.turbulence import turbulence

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
        model = _model(args, params)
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
        _print_json(data)
        return
    _print_gust(args, params, data)


def _print_gust(args: argparse.Namespace, params: Parameters, data: dict) -> None:
    from .loads.sampling import SAMPLES_PER_PERIOD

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

    print(_table(pd.DataFrame(rows), floatfmt=".5g"))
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


def _cmd_design(args: argparse.Namespace) -> None:
    from .design.synthesis import Weights, design, disk_margin, spillover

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
        full = _model(args, params)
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
        _print_json(data)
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
    print(_table(pd.DataFrame(rows), floatfmt=".5g"))
    if target is not None:
        print(f"wrote {args.out}")
    print(f"note: {params.note()}")


def _cmd_robust(args: argparse.Namespace) -> None:
    from .core.parallel import executor_from
    from .design.robust import (
        DEFAULT_UNCERTAINTY,
        robust_flutter,
        sensitivities,
        uncertainty_from,
        worst_case,
    )
    from .parameters import uncertainty_table

    params = parameters_from(args)
    table = uncertainty_table(args.params) if args.params is not None else None
    table = DEFAULT_UNCERTAINTY if table is None else table
    uncertain = uncertainty_from(table, params)
    speed_range = args.speed_range or params.default_speed_range()
    if args.samples < 2 * args.replicates:
        raise CLIError(
            f"--samples = {args.samples}: need at least 2 per replicate (--replicates {args.replicates}: {2 * args.replicates})"
        )
    with executor_from(args.executor, "--executor") as executor:
        result = robust_flutter(
            params,
            uncertain,
            samples=args.samples,
            replicates=args.replicates,
            order=args.order,
            speed_range=speed_range,
            closed_loop=not args.open_loop,
            executor=executor,
            seed=args.seed,
            progress=not args.quiet,
        )
    model = _model(args, params)
    names = [u.name for u in uncertain]
    loops = (False,) if args.open_loop else (False, True)
    data = {
        "samples": int(result.open_loop.size),
        "replicates": args.replicates,
        "speed_range": list(speed_range),
        "uncertainty": [dataclasses.asdict(u) for u in uncertain],
        "summary": result.summary().to_dict(orient="records"),
        "solves_per_sample": float(np.nanmean(result.solves)),
        "sensitivities": {},
        "worst_case": {},
        "parameters": params.values(),
        "assumed": sorted(params.assumed),
    }
    for loop in loops:
        key = "closed" if loop else "open"
        try:
            speed, sens = sensitivities(model, names, closed_loop=loop, speed_range=speed_range)
            data["sensitivities"][key] = {"speed": speed} | {
                s.name: {"exact": s.exact, "finite_difference": s.finite_difference, "relative": s.relative}
                for s in sens
            }
            data["worst_case"][key] = worst_case(
                model, uncertain, closed_loop=loop, speed_range=speed_range
            ).to_dict()
        except ParameterError as exc:
            data["sensitivities"][key] = data["worst_case"][key] = {"error": str(exc)}
    if args.json:
        _print_json(data)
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
    print(_table(pd.DataFrame(data["summary"]), floatfmt=".5g"))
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
        print(_table(pd.DataFrame(rows), floatfmt=".5g"))
    print(
        f"note: mean with its 95 % confidence interval over the replicates; solves per sample {data['solves_per_sample']:.1f}."
    )
    print(f"note: {params.note()}")


def _cmd_report(args: argparse.Namespace) -> None:
    from .report import check_report_folder, run_report
    from .reporting.page import ReportConfig

    params = parameters_from(args)
    folder = check_report_folder(args.out, "--out")
    run_report(ReportConfig(params, args.order, args.quick), folder, only=args.only, progress=not args.quiet)
    print(f"wrote {folder / 'index.md'}")


def _cmd_explore(args: argparse.Namespace) -> None:
    import matplotlib.pyplot as plt

    from .core.io import check_output
    from .reporting.explore import Explorer

    params = parameters_from(args)
    check_output(args.save_to, "--save-to")
    if plt.get_backend().lower() == "agg":
        raise CLIError(
            "no interactive matplotlib backend (no display); run it on a desktop or in Jupyter with ipympl"
        )
    explorer = Explorer(params, args.order, args.save_to)
    plt.show()
    print(f"explorer closed; Save writes {explorer.save_to}")


_FLAGS = {
    "open-loop": dict(action="store_true", help="the plant without the controller"),
    "json": dict(action="store_true", help="print one strict JSON object (null: infinite or undefined)"),
    "csv": dict(metavar="FILE", help="also write the result as CSV"),
    "quiet": dict(action="store_true", help="no progress bar"),
}


def _subcommand(
    sub,
    name: str,
    help: str,
    run: Callable[[argparse.Namespace], None],
    *,
    airspeed: bool = False,
    flags: Sequence[str] = (),
) -> argparse.ArgumentParser:
    """A subcommand with the model options, optionally the airspeed options, and common flags."""
    p = sub.add_parser(name, help=help)
    add_model_options(p)
    if airspeed:
        add_airspeed_options(p)
    for flag in flags:
        p.add_argument(f"--{flag}", **_FLAGS[flag])
    p.set_defaults(run=run)
    return p


STUDY_NAMES = (
    "simulation",
    "spectrum",
    "loci",
    "flutter",
    "margins",
    "certificate",
    "gain_design",
    "unsteady",
    "gusts",
    "synthesis",
)
"""The studies of `aeroflex.studies` (a test checks that the two lists agree; the parser names them
without importing the studies, which import matplotlib)."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``aeroflex`` command."""
    parser = OneLineParser(
        prog="aeroflex", description="Control engineering of a flexible wing with a tip store."
    )
    parser.add_argument("--version", action="version", version=f"aeroflex {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    p = _subcommand(
        sub,
        "spectrum",
        "eigenvalues of the reduced model",
        _cmd_spectrum,
        airspeed=True,
        flags=("open-loop", "json"),
    )
    p.add_argument("--count", type=_integer("--count"), default=10, help="eigenvalues shown (default 10)")

    p = _subcommand(
        sub,
        "locus",
        "root locus against a gain or airspeed, as a PNG (and CSV)",
        _cmd_locus,
        airspeed=True,
        flags=("open-loop", "csv", "quiet"),
    )
    p.add_argument(
        "--vary",
        choices=["k1", "k2", "ray", "airspeed"],
        required=True,
        help="k1 or k2 (the other loop closed), ray: (k1, k2) = kappa (k1, k2)_design, or airspeed",
    )
    p.add_argument(
        "--range",
        type=_range("--range", False),
        metavar="A:B",
        help="gain range (kappa on the ray), or airspeed range in m/s",
    )
    p.add_argument("--out", required=True, metavar="FILE.png", help="figure to write")

    p = _subcommand(
        sub,
        "flutter",
        "lowest flutter or divergence speed in a speed range",
        _cmd_flutter,
        flags=("open-loop", "json", "csv", "quiet"),
    )
    p.add_argument(
        "--speed-range",
        type=_range("--speed-range", False),
        metavar="A:B",
        help="airspeeds in m/s (default 0 to 30 U_ref)",
    )
    p.add_argument(
        "--k1-grid",
        type=_range("--k1-grid", True),
        metavar="A:B:N",
        help="closed-loop boundary over k1 values",
    )
    p.add_argument("--k2-grid", type=_range("--k2-grid", True), metavar="A:B:N", help="... and k2 values")
    p.add_argument(
        "--method",
        choices=["state-space", "pk", "k"],
        default="state-space",
        help="state-space (lag states, default), pk (p-k with exact C(k)) or k (k method); pk and k need Theodorsen loads",
    )

    p = _subcommand(
        sub,
        "margins",
        "gain, phase and disk margins against airspeed",
        _cmd_margins,
        flags=("csv", "quiet"),
    )
    speeds = p.add_mutually_exclusive_group(required=True)
    speeds.add_argument(
        "--speeds", type=_range("--speeds", True), metavar="A:B:N", help="N airspeeds from A to B m/s"
    )
    speeds.add_argument(
        "--speed-ratios",
        type=_range("--speed-ratios", True),
        metavar="A:B:N",
        help="N speed ratios U/U_ref from A to B",
    )
    p.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    p.add_argument("--no-disk", action="store_true", help="skip the MIMO disk margin")

    p = _subcommand(
        sub,
        "certify",
        "the paper's Lyapunov certificate beside the spectrum",
        _cmd_certify,
        airspeed=True,
        flags=("json", "quiet"),
    )
    eps = p.add_mutually_exclusive_group()
    eps.add_argument("--free-eps", action="store_true", help="optimise eps1, eps2 within their bounds too")
    eps.add_argument(
        "--eps1", type=_non_negative("--eps1"), help="eps1, 1/s (with --eps2; default the preset's)"
    )
    p.add_argument("--eps2", type=_non_negative("--eps2"), help="eps2, 1/s")
    p.add_argument(
        "--speed-range",
        type=_range("--speed-range", False),
        metavar="A:B",
        help="where to look for the closed-loop flutter speed, m/s (default 0 to 30 U_ref)",
    )
    p.add_argument(
        "--computed",
        action="store_true",
        help="also the best quadratic Lyapunov certificate of the model (SDP, cvxpy + Clarabel)",
    )
    p.add_argument("--K", type=_at_least("--K", 1.0), help="its constant K >= 1 (default the paper's K_E)")

    p = _subcommand(
        sub,
        "gust",
        "loads in certification gusts and turbulence (CS-25.341)",
        _cmd_gust,
        airspeed=True,
        flags=("open-loop", "json", "csv"),
    )
    p.add_argument(
        "--profile",
        choices=["step", "1-cos", "tuned", "turbulence"],
        default="tuned",
        help="sharp-edged, 1-cosine, tuned 1-cosine search (default) or continuous turbulence",
    )
    p.add_argument(
        "--gradient",
        type=_number_in("--gradient", 9.0, 107.0, "m"),
        metavar="H",
        help="1-cos gust gradient, 9 to 107 m (default 107)",
    )
    p.add_argument(
        "--amplitude",
        type=_number_in("--amplitude", -1e12, 1e12, "m/s"),
        metavar="W",
        help="peak gust velocity, m/s TAS (turbulence: U_sigma); default the CS-25 design value",
    )
    p.add_argument(
        "--altitude",
        type=_number_in("--altitude", 0.0, 18288.0, "m"),
        default=0.0,
        metavar="h",
        help="altitude of the gust definitions, 0 to 18288 m (default 0)",
    )
    p.add_argument(
        "--flight-profile-factor",
        type=_number_in("--flight-profile-factor", 1e-6, 1.0, ""),
        default=1.0,
        metavar="F_g",
        help="flight profile alleviation factor F_g, (0, 1] (default 1)",
    )
    p.add_argument(
        "--duration",
        type=_number_in("--duration", 1e-6, 1e6, "s"),
        metavar="T",
        help="length of the time history, s",
    )
    p.add_argument(
        "--time-step",
        type=_number_in("--time-step", 1e-9, 1e3, "s"),
        metavar="DT",
        help="sample interval, s (default from the modes and the gust)",
    )
    p.add_argument(
        "--spectrum", choices=["von-karman", "dryden"], help="turbulence spectrum (default von-karman)"
    )
    p.add_argument(
        "--exact-aerodynamics",
        action="store_true",
        help="turbulence: integrate with Theodorsen's C(k) and Sears' function instead of the lag states",
    )

    p = _subcommand(
        sub,
        "design",
        "controller synthesis on a modal reduction, with its spillover on full models",
        _cmd_design,
        airspeed=True,
        flags=("json",),
    )
    p.add_argument("--method", choices=["lqr", "lqg", "hinf", "pd"], required=True, help="synthesis method")
    p.add_argument(
        "--modes",
        type=_integer("--modes", 2 * MAX_ORDER),
        default=2,
        help="in-vacuo modes r of the design model (default 2)",
    )
    p.add_argument("--out", metavar="FILE.toml|FILE.npz", help="write the controller")
    p.add_argument(
        "--effort-force",
        type=_number_in("--effort-force", 1e-9, 1e12, "N"),
        default=1e3,
        metavar="L0",
        help="effort scale L0, N (default 1000)",
    )
    p.add_argument(
        "--effort-moment",
        type=_number_in("--effort-moment", 1e-9, 1e12, "N·m"),
        default=5e2,
        metavar="M0",
        help="effort scale M0, N·m (default 500)",
    )
    p.add_argument(
        "--sensor-noise",
        type=_number_in("--sensor-noise", 1e-9, 1e12, ""),
        default=1e-2,
        help="sensor noise relative to the tip response (default 0.01)",
    )

    p = _subcommand(
        sub,
        "robust",
        "flutter speed under parameter uncertainty: quasi-Monte Carlo, sensitivities, worst case",
        _cmd_robust,
        flags=("open-loop", "json", "quiet"),
    )
    p.add_argument(
        "--samples",
        type=_integer("--samples", 20_000),
        default=256,
        help="QMC samples, up to 20000 (default 256)",
    )
    p.add_argument(
        "--replicates", type=_integer("--replicates", 64), default=8, help="scrambled replicates (default 8)"
    )
    p.add_argument(
        "--seed",
        type=_integer("--seed", lower=0),
        default=0,
        help="seed of the scrambling, >= 0 (default 0)",
    )
    p.add_argument(
        "--executor", metavar="processes|dask://host:port", help="where to run the samples (default here)"
    )
    p.add_argument(
        "--speed-range",
        type=_range("--speed-range", False),
        metavar="A:B",
        help="airspeeds in m/s (default 0 to 30 U_ref)",
    )

    p = _subcommand(
        sub, "report", "run the studies and write the report folder", _cmd_report, flags=("quiet",)
    )
    p.add_argument("--out", default="reports", metavar="DIR", help="report folder (default reports)")
    p.add_argument(
        "--only",
        nargs="+",
        choices=STUDY_NAMES,
        metavar="STUDY",
        help=f"run only these studies ({', '.join(STUDY_NAMES)})",
    )
    p.add_argument("--quick", action="store_true", help="coarser grids, for a fast look")

    p = _subcommand(sub, "explore", "interactive root-locus explorer with sliders", _cmd_explore)
    p.add_argument(
        "--save-to", default="explore.toml", metavar="FILE.toml", help="where Save writes the parameters"
    )
    return parser


def _check_backend(command: str) -> None:
    """A bad ``MPLBACKEND`` is one line for the commands that open windows; the others draw into
    files with Agg and ignore it."""
    backend = os.environ.get("MPLBACKEND")
    if not backend:
        return
    try:
        importlib.import_module("matplotlib")
    except ValueError:
        for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
            del sys.modules[name]
        if command in DRAWING_COMMANDS:
            raise CLIError(
                f"MPLBACKEND = {backend!r}: not a matplotlib backend; unset it or name one"
            ) from None
        os.environ["MPLBACKEND"] = "Agg"
    if command not in DRAWING_COMMANDS:
        import matplotlib

        matplotlib.use("Agg")


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that staged outputs are discarded as on Ctrl-C."""


def _terminate(signum, frame) -> None:
    raise _Terminated


@contextlib.contextmanager
def _sigterm_discards() -> Iterator[None]:
    """While the command runs (in the main thread), SIGTERM unwinds it like Ctrl-C."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for bad input)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse has printed its one-line error, or --help / --version
        return int(exc.code or 0)
    try:
        with _sigterm_discards():
            _check_backend(args.command)
            args.run(args)
            sys.stdout.flush()
    except ParameterError as exc:
        return _fail(args.command, str(exc))
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        what = f"the parameter set is numerically degenerate here ({type(exc).__name__}: {one_line(exc)})"
        return _fail(args.command, what)
    except MemoryError:
        return _fail(
            args.command,
            "this run needs more memory than the machine has; use a lower order or a smaller grid",
        )
    except RecursionError:
        return _fail(args.command, "the input is nested too deeply to read")
    except BrokenPipeError:  # output piped into a reader that stopped early (e.g. head)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except _Terminated:
        _fail(args.command, "terminated; no output file was changed")
        return 143
    except KeyboardInterrupt:
        _fail(args.command, "interrupted; no output file was changed")
        return 130
    except OSError as exc:  # the output device: a full disk, a closed stream
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return _fail(args.command, f"cannot write the output ({exc.strerror or one_line(exc)})")
    return 0


def _fail(command: str, message: str) -> int:
    """Print one error line on stderr (if stderr can take it); status 2."""
    with contextlib.suppress(OSError):
        print(f"aeroflex {command}: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
