"""Matched-point flutter: the flutter speed at an altitude with the lattice's Mach number equal to the
flight Mach number there (docs/aerodynamics.md, "Matched-point flutter").

NASTRAN leaves the matching to its user: a PKNL run per density and Mach, then iteration by hand. Here
the Mach number of the doublet lattice follows the flutter speed over the speed of sound at the
altitude, ``M ← V_f(M) / a(h)``, until it moves less than `tol`; each Mach number's lattice is solved
anew (and kept in the disk cache), nothing is interpolated between Mach numbers. Strip theory is
Mach-free: one run at the altitude's density is the answer, and the result says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..core.atmosphere import eas_from_tas, isa
from ..core.errors import NumericalError, ParameterError
from ..core.results import Result
from ..model import Model
from ..parameters import Parameters
from .pk import pk_flutter

__all__ = ["MatchedFlutter", "matched_flutter", "MAX_MATCH_ITERATIONS", "MACH_LIMIT"]

MAX_MATCH_ITERATIONS = 20
"""Most Mach updates of one matched point."""

MACH_LIMIT = 0.95
"""Highest Mach number the match follows the flutter speed to (the lattice is subsonic)."""


@dataclass(frozen=True, eq=False)
class MatchedFlutter(Result):
    """The first instability at an altitude with the aerodynamics' Mach number matched to the flight's.

    Attributes
    ----------
    altitude : float
        Geopotential altitude, m.
    density, speed_of_sound : float
        ISA there, kg/m³ and m/s.
    speed_tas, speed_eas : float or None
        The first instability's airspeed, m/s (None: none in range).
    kind : str or None
        ``"flutter"`` or ``"divergence"``.
    mach : float or None
        Its flight Mach number, which the lattice's Mach number equals to `tol`.
    frequency : float or None
        rad/s.
    mode : str or None
    matched : bool
        False for Mach-free aerodynamics (strip theory), where nothing needs matching.
    iterations : ndarray, shape (m, 2)
        The lattice's Mach number and the flight Mach number it gave, per update.
    """

    altitude: float
    density: float
    speed_of_sound: float
    speed_tas: float | None
    speed_eas: float | None
    kind: str | None
    mach: float | None
    frequency: float | None
    mode: str | None
    matched: bool
    iterations: np.ndarray

    def to_pandas(self) -> pd.DataFrame:
        """The updates: ``lattice_mach`` and ``flight_mach``."""
        return pd.DataFrame(self.iterations, columns=["lattice_mach", "flight_mach"])

    def to_dict(self) -> dict:
        """The point (``altitude, density, speed_of_sound, speed_tas, speed_eas, kind, mach, frequency,
        mode, matched``) and the ``iterations`` (pairs of Mach numbers)."""
        names = (
            "altitude",
            "density",
            "speed_of_sound",
            "speed_tas",
            "speed_eas",
            "kind",
            "mach",
            "frequency",
            "mode",
            "matched",
        )
        return {name: getattr(self, name) for name in names} | {"iterations": self.iterations.tolist()}


def matched_flutter(
    parameters: Parameters,
    altitude: float,
    speed_range: tuple[float, float],
    *,
    order: int = 8,
    tol: float = 1e-6,
    progress: bool = False,
) -> MatchedFlutter:
    """The first instability (p-k, the wing without its controller) at a geopotential `altitude` (m) in a
    TAS `speed_range` (m/s), with the doublet lattice's Mach number matched to the flight Mach number to
    `tol`; for strip theory one run at the altitude's ISA density (``matched = False``)."""
    air = isa(altitude)
    density, sound = float(air.density), float(air.speed_of_sound)
    at_altitude = parameters.replace(air_density=density)
    lattice = parameters.aero.doublet_lattice
    mach = parameters.aero.mach if lattice else None
    history = []
    for _ in range(MAX_MATCH_ITERATIONS if lattice else 1):
        run = at_altitude.replace(mach=mach) if lattice else at_altitude
        first = pk_flutter(Model.build(run, order), speed_range, progress=progress).first
        flight = None if first is None else first["speed"] / sound
        if not lattice or first is None:
            break
        history.append((mach, flight))
        if flight > MACH_LIMIT:
            raise ParameterError(
                f"altitude = {altitude:g} m: the first instability at {first['speed']:.6g} m/s is Mach {flight:.4g}, "
                f"above the {MACH_LIMIT:g} the subsonic lattice is matched to"
            )
        if abs(flight - mach) <= tol:
            break
        mach = flight
    else:
        raise NumericalError(
            f"matched-point flutter at {altitude:g} m: the Mach number did not settle in {MAX_MATCH_ITERATIONS} updates"
        )
    point = first or {"speed": None, "kind": None, "frequency": None, "mode": None}
    speed = point["speed"]
    return MatchedFlutter(
        altitude,
        density,
        sound,
        speed,
        None if speed is None else float(eas_from_tas(speed, air)),
        point["kind"],
        flight,
        None if point["frequency"] is None else float(point["frequency"]),
        point["mode"],
        lattice,
        np.array(history, dtype=float).reshape(-1, 2),
    )
