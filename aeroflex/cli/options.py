"""What the subcommands share: one-line errors, number parsers, the model and airspeed options, the
common flags, and printing."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence

from ..core.errors import ParameterError
from ..core.io import strict_json
from ..parameters import MAX_SPEED_RATIO, Parameters, check_range, parse_value, preset
from ..structure.basis import DEFAULT_ORDER, MAX_ORDER


class CLIError(ParameterError):
    """Bad command-line input: printed as one line, exit status 2."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2 (every command line
    of aeroflex uses it)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def number(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be finite")
    return value


def finite(name: str) -> Callable[[str], float]:
    """Parser of any finite number (the library checks its range and names it)."""
    return lambda text: number(name, text)


def integer(name: str, upper: int | None = None, lower: int = 1) -> Callable[[str], int]:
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


def at_least(name: str, lower: float) -> Callable[[str], float]:
    """Parser of a finite number >= `lower`."""

    def parse(text: str) -> float:
        value = number(name, text)
        if value < lower:
            raise argparse.ArgumentTypeError(f"{name} = {text}: must be a finite number >= {lower:g}")
        return value

    return parse


def number_in(name: str, lower: float, upper: float, unit: str) -> Callable[[str], float]:
    """Parser of a finite number in ``[lower, upper]``."""
    units = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        value = number(name, text)
        if not lower <= value <= upper:
            raise argparse.ArgumentTypeError(f"{name} = {text}: must lie from {lower:g} to {upper:g}{units}")
        return value

    return parse


def non_negative(name: str) -> Callable[[str], float]:
    return at_least(name, 0.0)


def interval(name: str, count: bool) -> Callable[[str], tuple]:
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
    source.add_argument(
        "--preset", default="paper", help="parameter preset: paper, goland, hale or tapered (default paper)"
    )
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
        type=integer("--order", MAX_ORDER),
        default=DEFAULT_ORDER,
        help=f"basis functions per field, 1 to {MAX_ORDER} (default {DEFAULT_ORDER})",
    )


def add_flap_options(parser: argparse.ArgumentParser, through: bool = True) -> None:
    """``--flap`` (repeatable) and, with `through`, ``--through-flaps``."""
    parser.add_argument(
        "--flap",
        action="append",
        metavar="NAME:Y1:Y2:CHORD_FRACTION",
        help="a trailing-edge flap: its name, span from Y1 to Y2 (m) and chord fraction, or the NAME of a flap "
        "of the parameter file (repeatable; in place of the file's flaps)",
    )
    if through:
        parser.add_argument(
            "--through-flaps",
            action="store_true",
            help="fly the law through the flaps and their servos (the tip law by static allocation)",
        )


def add_airspeed_options(parser: argparse.ArgumentParser) -> None:
    """``--airspeed U`` or ``--speed-ratio S`` (default: the reference airspeed)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--airspeed", type=non_negative("--airspeed"), metavar="U", help="airspeed, m/s (default U_ref)"
    )
    group.add_argument(
        "--speed-ratio", type=non_negative("--speed-ratio"), metavar="S", help="airspeed as a ratio of U_ref"
    )


MODAL_SUBCOMMANDS = ("flutter", "envelope", "spectrum", "locus", "margins")
"""What runs on a modal parameter file so far (`aeroflex.modal`)."""


def parameters_from(args: argparse.Namespace) -> Parameters:
    """The parameter set the options name, with the ``--set`` overrides applied; a modal parameter
    file is refused in one line (`source_from` takes it)."""
    source = source_from(args)
    if not isinstance(source, Parameters):
        raise CLIError(
            f"{args.command} --params {args.params}: a modal parameter file runs "
            f"{', '.join(MODAL_SUBCOMMANDS)} so far, not {args.command}"
        )
    return source


def source_from(args: argparse.Namespace):
    """The parameter set the options name, with the ``--set`` overrides applied, or the modal model of a
    modal parameter file (`aeroflex.modal.ModalModel`, which takes no overrides)."""
    from ..modal import ModalModel, load_source

    params = load_source(args.params) if args.params is not None else preset(args.preset)
    if isinstance(params, ModalModel):
        for given, option in ((args.overrides, "--set"), (getattr(args, "flap", None), "--flap")):
            if given:
                raise CLIError(
                    f"{option} with a modal parameter file: its model is the file's arrays, which it does not change"
                )
        return params
    overrides: dict[str, float] = {}
    for item in args.overrides:
        name, sep, text = item.partition("=")
        if not sep:
            raise CLIError(f"--set {item!r}: expected NAME=VALUE")
        overrides[name.strip()] = parse_value(name.strip(), text)
    params = params.replace(**overrides)
    return params if not getattr(args, "flap", None) else params.replace(flaps=flaps_given(args.flap, params))


def at_altitude(source, altitude: float | None, option: str = "--altitude"):
    """The parameter set (or modal model) with the ISA density at `altitude` (m), or as it is without one;
    refused in one line where the air's density is not what its loads take."""
    if altitude is None:
        return source
    from ..core.atmosphere import isa

    density = float(isa(altitude).density)
    if not isinstance(source, Parameters):  # a modal model: its density is in the file's units
        if source.units != "SI":
            raise CLIError(
                f'{option} with a modal file in its own units: the ISA density is in kg/m3 (say units = "SI")'
            )
        import dataclasses

        return dataclasses.replace(source, air_density=density)
    if not source.aero.air_density > 0:
        raise CLIError(
            f"{option} {altitude:g}: the coefficient law takes its coefficients at U_ref, not an air density; "
            "give a parameter set with strips (air_density, chord, ...)"
        )
    return source.replace(air_density=density)


def flaps_given(items: Sequence[str], params: Parameters) -> tuple:
    """The flaps ``--flap`` names: each ``NAME:Y1:Y2:CHORD_FRACTION``, or the NAME of a flap of the
    parameter set."""
    from ..spanwise import flap_named, parse_flap

    hint = "; or give NAME:Y1:Y2:CHORD_FRACTION"
    own = params.aero.flaps
    return tuple(parse_flap(i) if ":" in i else flap_named(own, i, "--flap", hint) for i in items)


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


def model_from(args: argparse.Namespace, params: Parameters):
    from ..model import Model

    return Model.build(params, args.order)


def print_json(data) -> None:
    print(strict_json(data))


def format_table(frame, index: bool = False, floatfmt: str = ".6g", **rename) -> str:
    from tabulate import tabulate

    return tabulate(frame.rename(columns=rename), headers="keys", showindex=index, floatfmt=floatfmt)


FLAGS = {
    "open-loop": dict(action="store_true", help="the plant without the controller"),
    "json": dict(action="store_true", help="print one strict JSON object (null: infinite or undefined)"),
    "csv": dict(metavar="FILE", help="also write the result as CSV"),
    "quiet": dict(action="store_true", help="no progress bar"),
    "speed-range": dict(
        type=interval("--speed-range", False), metavar="A:B", help="airspeeds in m/s (default 0 to 30 U_ref)"
    ),
}


def subcommand(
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
        p.add_argument(f"--{flag}", **FLAGS[flag])
    p.set_defaults(run=run, command=name)
    return p
