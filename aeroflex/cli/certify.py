"""``aeroflex certify``."""

from __future__ import annotations

import argparse
import math

from .options import (
    airspeed_from,
    at_least,
    flight_data,
    flight_lines,
    flight_of,
    interval,
    model_from,
    non_negative,
    parameters_from,
    print_end_notes,
    print_json,
    subcommand,
)


def run(args: argparse.Namespace) -> None:
    params = parameters_from(args)  # bad input is refused before the analyses load
    condition = flight_of(args, params)
    from ..certify.comparison import certify

    found = certify(
        model_from(args, params),
        airspeed=airspeed_from(args, params),
        eps1=args.eps1,
        eps2=args.eps2,
        free_eps=args.free_eps,
        speed_range=args.speed_range,
        computed=args.computed,
        K=args.K,
        progress=not args.quiet,
    )
    if args.json:
        print_json(found.to_dict() | flight_data(condition))
        return
    if found.comparison is None:
        _print_computed(found.computed)
        print_end_notes(params, flight_lines(condition))
        return
    _print_comparison(found.comparison)
    if found.computed is not None:
        _print_computed(found.computed)
    if found.comparison.certificate.absolute_values_used:
        print("note: some aerodynamic coefficients are negative; the bounds use their absolute values.")
    print_end_notes(params, flight_lines(condition))


def _print_comparison(result) -> None:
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


def _print_computed(computed) -> None:
    lo, hi = computed.speed_range
    if computed.spectral_energy_rate <= 0:
        print("  best quadratic certificate: none, the model is not asymptotically stable at this airspeed")
    else:
        print(
            f"  best quadratic certificate at K = {computed.K:.6g}: Lambda = {computed.rate:.6g} 1/s "
            f"(front converged at N = {computed.order}); numerical abscissa {computed.numerical_abscissa:.3g} 1/s"
        )
    speed = computed.certified_speed
    shown = f"beyond {lo:g}..{hi:g} m/s" if math.isinf(speed) else f"{speed:.6g} m/s"
    print(f"  computed certified speed at K = {computed.K:.6g}: {shown}")


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(
        sub,
        "certify",
        "the paper's Lyapunov certificate beside the spectrum",
        run,
        airspeed=True,
        flags=("json", "quiet"),
    )
    eps = p.add_mutually_exclusive_group()
    eps.add_argument("--free-eps", action="store_true", help="optimise eps1, eps2 within their bounds too")
    eps.add_argument(
        "--eps1", type=non_negative("--eps1"), help="eps1, 1/s (with --eps2; default the preset's)"
    )
    p.add_argument("--eps2", type=non_negative("--eps2"), help="eps2, 1/s")
    p.add_argument(
        "--speed-range",
        type=interval("--speed-range", False),
        metavar="A:B",
        help="where to look for the closed-loop flutter speed, m/s (default 0 to twice the wing's divergence speed, or where its lowest mode has k = 0.05; under the coefficient law 0 to 30 U_ref)",
    )
    p.add_argument(
        "--computed",
        action="store_true",
        help="also the best quadratic Lyapunov certificate of the model (SDP, cvxpy + Clarabel)",
    )
    p.add_argument("--K", type=at_least("--K", 1.0), help="its constant K >= 1 (default the paper's K_E)")
