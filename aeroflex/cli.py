"""The ``aeroflex`` command line: thin subcommands over the Python API."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
from collections.abc import Callable, Sequence

import numpy as np
from tabulate import tabulate

from . import __version__
from .io import write_text
from .model import DEFAULT_ORDER, Model
from .parameters import ParameterError, Parameters, load_toml, preset
from .spectrum import ACCUMULATION_NOTE, kelvin_voigt_cutoff, spectral_abscissa, spectrum

__all__ = ["main", "CLIError"]


class CLIError(ValueError):
    """Bad command-line input: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _positive_int(name: str) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be an integer >= 1") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{name} = {value}: must be an integer >= 1")
        return value

    return parse


def _non_negative(name: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be a number >= 0") from None
        if not math.isfinite(value) or value < 0:
            raise argparse.ArgumentTypeError(f"{name} = {value}: must be a finite number >= 0")
        return value

    return parse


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
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: need 0 <= A < B, finite")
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
        type=_positive_int("--order"),
        default=DEFAULT_ORDER,
        help=f"basis functions per field (default {DEFAULT_ORDER})",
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
    params = load_toml(args.params) if args.params else preset(args.preset)
    overrides: dict[str, float] = {}
    for item in args.overrides:
        name, sep, text = item.partition("=")
        if not sep:
            raise CLIError(f"--set {item!r}: expected NAME=VALUE")
        try:
            overrides[name.strip()] = float(text)
        except ValueError:
            raise CLIError(f"--set {item!r}: value {text!r} is not a number") from None
    return params.replace(**overrides)


def speed_ratio_from(args: argparse.Namespace, params: Parameters) -> float:
    """Speed ratio s = U / U_ref from ``--airspeed`` or ``--speed-ratio``."""
    if args.airspeed is not None:
        return args.airspeed / params.aero.U_ref
    return 1.0 if args.speed_ratio is None else args.speed_ratio


def _cmd_spectrum(args: argparse.Namespace) -> None:
    params = parameters_from(args)
    s = speed_ratio_from(args, params)
    spec = spectrum(Model.build(params, args.order), s, closed_loop=not args.open_loop)
    shown = spec.to_frame().head(args.count)
    airspeed = s * params.aero.U_ref
    if args.json:
        out = {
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
        print(json.dumps(out, indent=2))
        return
    loop = "closed loop (paper's PD law)" if spec.closed_loop else "open loop"
    print(
        f"Spectrum, {loop}, airspeed {airspeed:g} m/s (s = {s:g}), "
        f"integrated-Legendre basis, N = {spec.order} per field ({spec.eigenvalues.size} states)"
    )
    print(
        tabulate(
            shown.rename(
                columns={
                    "real": "Re (1/s)",
                    "imag": "Im (1/s)",
                    "frequency": "frequency (rad/s)",
                    "damping_ratio": "damping ratio",
                }
            ),
            headers="keys",
            floatfmt=".6g",
        )
    )
    print(f"spectral abscissa: {spec.spectral_abscissa:.9g} 1/s")
    if math.isfinite(kelvin_voigt_cutoff(params)):
        print(f"note: {ACCUMULATION_NOTE} Here -1/(2 eta) = {kelvin_voigt_cutoff(params):g} 1/s.")
    print(f"note: {params.note()}")


def _write_csv(frame, path: str) -> None:
    write_text(path, frame.to_csv(index=False))


def _cmd_locus(args: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from .locus import airspeed_locus, gain_locus
    from .plots import plot_airspeed_locus, plot_gain_locus, save_figure

    params = parameters_from(args)
    model = Model.build(params, args.order)
    if args.vary == "airspeed":
        data = airspeed_locus(model, args.range, closed_loop=not args.open_loop)
        save_figure(plot_airspeed_locus(data), args.out)
        frame = data.to_frame()
        summary = f"{frame['branch'].nunique()} branches over {data.airspeed.size} airspeeds"
    else:
        if args.open_loop:
            raise CLIError("--open-loop applies to --vary airspeed only")
        data = gain_locus(model, args.vary, gain_range=args.range, speed_ratio=speed_ratio_from(args, params))
        save_figure(plot_gain_locus(data).figure, args.out)
        frame = data.to_frame()
        summary = f"{data.loci.shape[1]} branches over {data.gains.size} gains"
    if args.csv:
        _write_csv(frame, args.csv)
    print(f"wrote {args.out}" + (f" and {args.csv}" if args.csv else "") + f" ({summary})")
    print(f"note: {params.note()}")


def _cmd_flutter(args: argparse.Namespace) -> None:
    from .flutter import boundary_table, flutter_boundary

    params = parameters_from(args)
    model = Model.build(params, args.order)
    if (args.k1_grid is None) != (args.k2_grid is None):
        raise CLIError("--k1-grid and --k2-grid go together")
    if args.k1_grid is not None:
        if args.open_loop:
            raise CLIError("--open-loop does not apply to a (k1, k2) grid")
        table = boundary_table(
            model,
            np.linspace(*args.k1_grid),
            np.linspace(*args.k2_grid),
            args.speed_range,
            progress=not args.quiet,
        )
        if args.csv:
            _write_csv(table, args.csv)
        if args.json:
            print(table.to_json(orient="records", indent=2))
        else:
            print(tabulate(table, headers="keys", showindex=False, floatfmt=".6g"))
            print(f"note: {params.note()}")
        return
    bnd = flutter_boundary(model, args.speed_range, closed_loop=not args.open_loop)
    if args.json:
        print(json.dumps(bnd.to_dict(), indent=2))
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


def _cmd_margins(args: argparse.Namespace) -> None:
    from .margins import margins_table

    params = parameters_from(args)
    model = Model.build(params, args.order)
    if args.speeds is not None:
        lo, hi, n = args.speeds
        ratios = np.linspace(lo, hi, n) / params.aero.U_ref
    else:
        ratios = np.linspace(*args.speed_ratios)
    table = margins_table(model, ratios, disk=not args.no_disk, progress=not args.quiet)
    if args.csv:
        _write_csv(table, args.csv)
    if args.markdown:
        print(table.to_markdown(index=False, floatfmt=".5g"))
    else:
        print(tabulate(table, headers="keys", showindex=False, floatfmt=".5g"))
    print(
        "note: *_wcg is the gain-crossover frequency (phase margin), *_wcp the phase-crossover "
        "frequency (gain margin), rad/s; each loop is broken at the plant input with the other closed."
    )
    print(f"note: {params.note()}")


def _cmd_certify(args: argparse.Namespace) -> None:
    from .certificate import certified_speed, optimise
    from .flutter import flutter_boundary

    params = parameters_from(args)
    s = speed_ratio_from(args, params)
    if (args.eps1 is None) != (args.eps2 is None):
        raise CLIError("--eps1 and --eps2 go together")
    eps = dict(eps1=args.eps1, eps2=args.eps2)
    cert = optimise(params, speed_ratio=s, free_eps=args.free_eps, **eps)
    model = Model.build(params, args.order)
    controller = dataclasses.replace(params.controller, eps1=cert.eps1, eps2=cert.eps2)
    abscissa = float(spectral_abscissa(model.state_matrix(s, eps1=cert.eps1, eps2=cert.eps2)))
    speed = certified_speed(params, free_eps=args.free_eps, progress=not args.quiet, **eps)
    speed_range = args.speed_range or (0.0, 30.0 * params.aero.U_ref)
    flutter = flutter_boundary(model, speed_range, controller=controller)
    out = {
        "assumption_holds": cert.holds,
        "failed": list(cert.failed),
        "K_m1": cert.constants.K_m1,
        "K_m2": cert.constants.K_m2,
        "eps1_star": cert.constants.eps1_star,
        "eps2_star": cert.constants.eps2_star,
        "eps1": cert.eps1,
        "eps2": cert.eps2,
        "lambdas": cert.lambdas,
        "mu3": cert.mu3,
        "mu6": cert.mu6,
        "mu_m": cert.mu_m,
        "alpha": cert.alpha,
        "rate": _finite(cert.rate),
        "K_E": cert.K_E,
        "K_omega": cert.K_omega,
        "K_omega_y": cert.K_omega_y,
        "K_phi": cert.K_phi,
        "multipliers": cert.multipliers,
        "spectral_abscissa": abscissa,
        "spectral_energy_rate": -2 * abscissa,
        "conservatism": _finite(-2 * abscissa / cert.rate) if cert.holds else None,
        "certified_speed": speed,
        "flutter_speed": flutter.speed,
        "flutter_status": flutter.status,
        "flutter_speed_range": list(speed_range),
        "airspeed": s * params.aero.U_ref,
        "absolute_values_used": cert.absolute_values_used,
        "assumed": sorted(params.assumed),
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return
    verdict = "holds" if cert.holds else f"fails ({', '.join(cert.failed)})"
    print(
        f"Assumption 1 {verdict} at eps1 = {cert.eps1:.6g}, eps2 = {cert.eps2:.6g} 1/s, airspeed {out['airspeed']:g} m/s"
    )
    print(
        f"  K_m1 = {cert.constants.K_m1:.6g}, K_m2 = {cert.constants.K_m2:.6g}, "
        f"eps1* = {cert.constants.eps1_star:.6g}, eps2* = {cert.constants.eps2_star:.6g}"
    )
    if cert.holds:
        print(
            f"  certified rate Lambda = {cert.rate:.6g} 1/s, K_E = {cert.K_E:.6g}: E(t) <= K_E E(0) exp(-Lambda t)"
        )
        print(
            f"  true energy decay rate -2 s(A_N) = {-2 * abscissa:.6g} 1/s: the certificate is "
            f"{out['conservatism']:.4g} times slower"
        )
    flutter_text = "none" if flutter.speed is None else f"{flutter.speed:.6g} m/s"
    print(
        f"  certified speed {speed:.6g} m/s; closed-loop flutter speed in {speed_range[0]:g}..{speed_range[1]:g} m/s: "
        f"{flutter_text}"
    )
    if cert.absolute_values_used:
        print("note: some aerodynamic coefficients are negative; the bounds use their absolute values.")
    print(f"note: {params.note()}")


def _cmd_report(args: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from .report import ReportConfig, run_report

    params = parameters_from(args)
    out = run_report(
        ReportConfig(params, args.order, args.quick), args.out, only=args.only, progress=not args.quiet
    )
    print(f"wrote {out / 'index.md'}")


def _cmd_explore(args: argparse.Namespace) -> None:
    import matplotlib.pyplot as plt

    from .explore import Explorer

    params = parameters_from(args)
    if plt.get_backend().lower() == "agg":
        raise CLIError(
            "no interactive matplotlib backend (no display); run it on a desktop or in Jupyter with ipympl"
        )
    explorer = Explorer(params, args.order, args.save_to)
    plt.show()
    print(f"explorer closed; Save writes {explorer.save_to}")


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


_FLAGS = {
    "open-loop": dict(action="store_true", help="the plant without the controller"),
    "json": dict(action="store_true", help="print one JSON object"),
    "csv": dict(metavar="FILE", help="also write the result as CSV"),
    "quiet": dict(action="store_true", help="no progress display"),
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``aeroflex`` command."""
    from .report import STUDY_NAMES

    parser = _Parser(prog="aeroflex", description="Control engineering of a flexible wing with a tip store.")
    parser.add_argument("--version", action="version", version=f"aeroflex {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = _subcommand(
        sub,
        "spectrum",
        "eigenvalues of the reduced model",
        _cmd_spectrum,
        airspeed=True,
        flags=("open-loop", "json"),
    )
    p.add_argument(
        "--count", type=_positive_int("--count"), default=10, help="eigenvalues shown (default 10)"
    )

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
        help="airspeeds in m/s (default 0 to 3 U_ref)",
    )
    p.add_argument(
        "--k1-grid",
        type=_range("--k1-grid", True),
        metavar="A:B:N",
        help="closed-loop boundary over k1 values",
    )
    p.add_argument("--k2-grid", type=_range("--k2-grid", True), metavar="A:B:N", help="... and k2 values")

    p = _subcommand(
        sub, "margins", "gain, phase and disk margins against airspeed", _cmd_margins, flags=("csv", "quiet")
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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for bad input)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse has printed its one-line error, or --help / --version
        return int(exc.code or 0)
    try:
        args.run(args)
    except (ParameterError, CLIError) as exc:
        print(f"aeroflex {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a reader that stopped early (e.g. head)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
