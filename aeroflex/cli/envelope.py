"""``aeroflex envelope``."""

from __future__ import annotations

import argparse

from ..core.io import OutputFiles
from ..core.limits import MAX_ALTITUDES, REQUIRED_DAMPING
from .options import finite, format_table, number, number_in, print_json, source_from, subcommand


def run(args: argparse.Namespace) -> None:
    source = source_from(args)  # bad input is refused before the analyses load
    from ..certify.envelope import envelope, failures_of
    from ..core.parallel import executor_from
    from ..parameters import Parameters, file_table

    failures = ()
    if args.params is not None and isinstance(source, Parameters):
        tables = file_table(args.params, "failures")
        failures = () if tables is None else failures_of(tables, f"parameter file {args.params!r}")
    with OutputFiles() as out:
        csv = out.add(args.csv, "--csv") if args.csv is not None else None
        png = out.add(args.out, "--out") if args.out is not None else None
        with executor_from(args.executor, "--executor") as executor:
            where = {} if args.altitudes is None else {"altitudes": args.altitudes}
            result = envelope(
                source,
                vd=args.vd,
                md=args.md,
                **where,
                closed_loop=not args.open_loop,
                failures=failures,
                damping=args.damping,
                lowest=args.lowest,
                order=args.order,
                executor=executor,
                progress=not args.quiet,
            )
        if csv is not None:
            out.write(csv, result.to_pandas().to_csv(index=False))
        if png is not None:
            from ..plotting.figures import figure_png

            out.write(png, figure_png(result.plot().figure))
    data = result.to_dict()
    if args.json:
        print_json(data)
        return
    _print_envelope(data)
    print(f"note: {source.note()}")


MACH = {
    "matched": "the lattice at the flight Mach number (matched)",
    "mach-free": "strip theory, Mach-free",
    "table": "the modal file's table, at its one Mach number",
}


def _print_envelope(data: dict) -> None:
    import pandas as pd

    print(
        f"Flutter clearance: V_D = {data['vd']:g} m/s EAS, M_D = {data['md']:g}; boundary {data['factor']:g} V_D and "
        f"{data['factor']:g} M_D; the critical mode's damping g <= -{data['damping_limit']:g} up to V_D; aerodynamics: {MACH[data['mach']]}"
    )
    columns = {
        "altitude": "altitude (m)",
        "flutter_eas": "EAS (m/s)",
        "flutter_tas": "TAS (m/s)",
        "flutter_mach": "Mach",
        "kind": "kind",
        "mode": "mode",
        "frequency_hz": "Hz",
        "boundary_eas": "boundary EAS",
        "margin": "margin",
        "damping_g": "g at V_D",
        "cleared": "cleared",
    }
    for case in data["cases"]:
        loop = "closed loop" if case["closed_loop"] else "open loop"
        if data["closed_loop"] and not case["closed_loop"]:
            loop += ": no law closes it"
        print(f"\n{case['name']} ({loop}): {'cleared' if case['cleared'] else 'NOT CLEARED'}")
        table = pd.DataFrame(case["rows"])[list(columns)]
        table["margin"] = 100 * table["margin"].astype(float)
        table = table.rename(columns=columns | {"margin": "margin (%)"})
        print(format_table(table, floatfmt=".5g"))
        for row in case["rows"]:
            if row["kind"] is None:
                print(
                    f"  nan at {row['altitude']:g} m: no instability below the search limit, {row['search_eas']:.5g} m/s EAS"
                )
    limiting = data["limiting"]
    verdict = "cleared" if data["cleared"] else "NOT CLEARED"
    where = (
        ""
        if limiting is None
        else f"; lowest margin {100 * limiting['margin']:+.2f} % ({limiting['case']}, {limiting['altitude']:g} m)"
    )
    print(
        f"\nenvelope: {verdict} in every case{where}" if data["cleared"] else f"\nenvelope: {verdict}{where}"
    )


def altitudes(text: str):
    """``H`` (one altitude, m) or ``A:B:N`` (N altitudes from A to B)."""
    import numpy as np

    parts = text.split(":")
    if len(parts) == 1:
        return np.array([number("--altitudes", text)])
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"--altitudes = {text!r}: expected H or A:B:N (metres, N altitudes)")
    lo, hi = number("--altitudes", parts[0]), number("--altitudes", parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise argparse.ArgumentTypeError(f"--altitudes = {text!r}: N must be an integer") from None
    if not 1 <= count <= MAX_ALTITUDES or not lo <= hi:
        raise argparse.ArgumentTypeError(
            f"--altitudes = {text!r}: need A <= B and N from 1 to {MAX_ALTITUDES}"
        )
    return np.linspace(lo, hi, count)


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = subcommand(
        sub,
        "envelope",
        "flutter clearance over altitude against V_D and M_D (CS-25.629), with failure cases",
        run,
        flags=("open-loop", "json", "csv", "quiet"),
    )
    p.add_argument(
        "--vd",
        required=True,
        type=finite("--vd"),
        metavar="EAS",
        help="design dive speed V_D, equivalent airspeed in m/s",
    )
    p.add_argument(
        "--md",
        required=True,
        type=finite("--md"),
        metavar="MACH",
        help="design dive Mach number M_D (1.15 M_D within the lattice's tables, to Mach 0.9)",
    )
    p.add_argument(
        "--altitudes",
        type=altitudes,
        metavar="A:B:N",
        help="altitudes in m (ISA, geopotential, 0 to 20000): one H, or N from A to B (default 0 to 12000 every 2000)",
    )
    p.add_argument(
        "--damping",
        type=number_in("--damping", 0.0, 1.0, ""),
        default=REQUIRED_DAMPING,
        metavar="G",
        help=f"the damping g the critical mode keeps up to V_D (default {REQUIRED_DAMPING:g})",
    )
    p.add_argument(
        "--lowest",
        type=finite("--lowest"),
        default=0.0,
        metavar="EAS",
        help="the envelope's lowest speed, EAS in m/s (a stall speed, or where the law engages; default 0)",
    )
    p.add_argument("--out", metavar="FILE.png", help="also draw the V-h diagram")
    p.add_argument(
        "--executor", metavar="processes|dask://host:port", help="where to run the points (default here)"
    )
