"""NASTRAN's answer: the flutter summaries of a SOL 145 ``.f06`` file, and their crossings beside
aeroflex's (docs/nastran.md, "Reading NASTRAN's answer").

A flutter summary in the f06 is a block per point (mode): a line with ``POINT =``, ``MACH NUMBER =``,
``DENSITY RATIO =`` and ``METHOD =``, a header with ``KFREQ``, then rows of seven numbers: KFREQ,
1/KFREQ, velocity, damping g, frequency (Hz) and the complex eigenvalue. Its crossings are found as
aeroflex's are, where g changes sign between two velocities of a point.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from control import ControlPlot

from ..analysis.summary import FlutterSummary
from ..core.errors import ParameterError
from ..core.results import Result
from ..plotting.flutter import crossings_comparison_plot
from .bulk import FORTRAN_REAL, fortran_float

__all__ = ["F06Point", "read_f06", "Comparison", "compare_crossings"]

_ROW = re.compile(rf"^\s*(?:{FORTRAN_REAL}\s+){{6}}{FORTRAN_REAL}\s*$")


@dataclass(frozen=True)
class F06Point:
    """One point (mode) of an f06 flutter summary: its Mach number, density ratio and method, and its rows
    ``kfreq, inverse_kfreq, velocity, damping_g, frequency_hz, real, imag`` (n × 7)."""

    point: int
    mach: float
    density_ratio: float
    method: str
    rows: np.ndarray

    def crossings(self) -> list[dict]:
        """Where its damping g changes sign, interpolated between its velocities (as aeroflex's summary
        finds them): ``velocity``, ``frequency_hz``, ``slope``, ``direction``."""
        velocity, kfreq, omega = self.rows[:, 2], self.rows[:, 0], 2 * math.pi * self.rows[:, 4]
        roots = omega * (self.rows[:, 3] / 2 + 1j)
        semichord = float(np.median(kfreq * velocity / np.where(omega > 0, omega, np.nan)))
        summary = FlutterSummary(
            self.method.lower(), (f"POINT {self.point}",), velocity[:, None], roots[:, None], semichord
        )
        return summary.crossings()


def read_f06(path: str | Path) -> list[F06Point]:
    """The flutter summaries of an f06 file, point by point; a file without one is one line."""
    path = Path(path)
    try:
        lines = path.read_bytes().decode("ascii", errors="replace").splitlines()
    except OSError as exc:
        raise ParameterError(f"f06 file {str(path)!r}: cannot be read ({exc.strerror or exc})") from None
    points, current, rows = [], None, []
    for line in lines:
        head = re.search(r"POINT\s*=\s*(\d+)", line)
        if head and "METHOD" in line.upper():
            if current is not None and rows:
                points.append(F06Point(*current, np.array(rows)))
            mach = re.search(rf"MACH NUMBER\s*=\s*({FORTRAN_REAL})", line)
            ratio = re.search(rf"DENSITY RATIO\s*=\s*({FORTRAN_REAL})", line)
            method = re.search(r"METHOD\s*=\s*(\w+)", line)
            current = (
                int(head.group(1)),
                fortran_float(mach.group(1)) if mach else math.nan,
                fortran_float(ratio.group(1)) if ratio else math.nan,
                method.group(1).upper() if method else "PK",
            )
            rows = []
        elif current is not None and _ROW.match(line):
            rows.append([fortran_float(v) for v in line.split()])
    if current is not None and rows:
        points.append(F06Point(*current, np.array(rows)))
    if not points:
        raise ParameterError(f"f06 file {str(path)!r}: holds no flutter summary (POINT = ... METHOD = ...)")
    return points


@dataclass(frozen=True, eq=False)
class Comparison(Result):
    """aeroflex's crossings beside an f06's, at each Mach number and density ratio, in velocity order: the
    table ``mach``, ``density_ratio``, ``f06_velocity``, ``aeroflex_velocity``, ``velocity_difference``
    (relative), ``f06_frequency_hz``, ``aeroflex_frequency_hz``, ``direction`` (NaN where one side has
    fewer crossings)."""

    table: pd.DataFrame

    def to_pandas(self) -> pd.DataFrame:
        return self.table

    def to_dict(self) -> dict:
        """``crossings``: the table's records."""
        return {"crossings": self.table.to_dict("records")}

    def plot(self, ax=None, *, title: str | None = None) -> ControlPlot:
        """aeroflex's crossings against the f06's (`aeroflex.plotting.flutter.crossings_comparison_plot`)."""
        return crossings_comparison_plot(self, ax, title=title)


def compare_crossings(result, points: list[F06Point]) -> Comparison:
    """aeroflex's `Sol145` crossings beside the f06's `points`, pairing each Mach number and density ratio's
    crossings of either side in the order of their velocities."""
    theirs: dict[tuple[float, float], list[dict]] = {}
    for p in points:
        theirs.setdefault((round(p.mach, 6), round(p.density_ratio, 6)), []).extend(p.crossings())
    ours: dict[tuple[float, float], list[dict]] = {}
    for c in result.crossings():
        ours.setdefault((round(c["mach"], 6), round(c["density_ratio"], 6)), []).append(c)
    rows = []
    for key in sorted(set(theirs) | set(ours)):
        a = sorted(theirs.get(key, []), key=lambda c: c["velocity"])
        b = sorted(ours.get(key, []), key=lambda c: c["velocity"])
        for i in range(max(len(a), len(b))):
            f, o = (a[i] if i < len(a) else None), (b[i] if i < len(b) else None)
            rows.append(
                {
                    "mach": key[0],
                    "density_ratio": key[1],
                    "f06_velocity": f["velocity"] if f else math.nan,
                    "aeroflex_velocity": o["velocity"] if o else math.nan,
                    "velocity_difference": o["velocity"] / f["velocity"] - 1 if f and o else math.nan,
                    "f06_frequency_hz": f["frequency_hz"] if f else math.nan,
                    "aeroflex_frequency_hz": o["frequency_hz"] if o else math.nan,
                    "direction": (o or f)["direction"],
                }
            )
    return Comparison(pd.DataFrame(rows))
