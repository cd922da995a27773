"""The ``aeroflex`` command line: thin subcommands over the Python API."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Callable, Sequence

from tabulate import tabulate

from . import __version__
from .model import DEFAULT_ORDER, Model
from .parameters import ParameterError, Parameters, load_toml, preset
from .spectrum import ACCUMULATION_NOTE, kelvin_voigt_cutoff, spectrum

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


def add_model_options(parser: argparse.ArgumentParser) -> None:
    """The options every subcommand shares: parameter source, overrides and basis order."""
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--preset", default="paper", help="parameter preset: paper or goland (default paper)")
    source.add_argument("--params", metavar="FILE.toml", help="parameter file (TOML)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                        help="override one parameter by name (repeatable)")  # fmt: skip
    parser.add_argument("--order", type=_positive_int("--order"), default=DEFAULT_ORDER,
                        help=f"basis functions per field (default {DEFAULT_ORDER})")  # fmt: skip


def add_airspeed_options(parser: argparse.ArgumentParser) -> None:
    """``--airspeed U`` or ``--speed-ratio S`` (default: the reference airspeed)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--airspeed", type=_non_negative("--airspeed"), metavar="U",
                       help="airspeed, m/s (default U_ref)")  # fmt: skip
    group.add_argument("--speed-ratio", type=_non_negative("--speed-ratio"), metavar="S",
                       help="airspeed as a ratio of U_ref")  # fmt: skip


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
            "eigenvalues": [{"real": float(r) + 0.0, "imag": float(i) + 0.0} for r, i in zip(shown.real, shown.imag)],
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
    print(f"Spectrum, {loop}, airspeed {airspeed:g} m/s (s = {s:g}), "
          f"integrated-Legendre basis, N = {spec.order} per field ({spec.eigenvalues.size} states)")  # fmt: skip
    print(tabulate(shown.rename(columns={"real": "Re (1/s)", "imag": "Im (1/s)",
                                         "frequency": "frequency (rad/s)", "damping_ratio": "damping ratio"}),
                   headers="keys", floatfmt=".6g"))  # fmt: skip
    print(f"spectral abscissa: {spec.spectral_abscissa:.9g} 1/s")
    if math.isfinite(kelvin_voigt_cutoff(params)):
        print(f"note: {ACCUMULATION_NOTE} Here -1/(2 eta) = {kelvin_voigt_cutoff(params):g} 1/s.")
    print(f"note: {params.note()}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``aeroflex`` command."""
    parser = _Parser(prog="aeroflex", description="Control engineering of a flexible wing with a tip store.")
    parser.add_argument("--version", action="version", version=f"aeroflex {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("spectrum", help="eigenvalues of the reduced model")
    add_model_options(p)
    add_airspeed_options(p)
    p.add_argument("--open-loop", action="store_true", help="the plant without the controller")
    p.add_argument("--count", type=_positive_int("--count"), default=10, help="eigenvalues shown (default 10)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_spectrum)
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
