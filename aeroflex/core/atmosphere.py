"""The standard atmosphere and the airspeeds of flight: ISA (ICAO 1993, through `ambiance`) and the
conversions among true (TAS), equivalent (EAS) and calibrated (CAS) airspeed and Mach number.

Altitudes are geopotential (pressure) altitudes in metres, as flight levels and the ICAO tables give
them, from sea level to 20 km (the troposphere and the lower stratosphere). An offset ΔISA (K) shifts
the temperature at the same pressure, so the density falls by T/(T + ΔISA) and the speed of sound grows
as √(T + ΔISA). SI throughout; `KNOT` converts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .errors import ParameterError
from .results import Result

__all__ = [
    "Atmosphere",
    "isa",
    "KNOT",
    "SEA_LEVEL_DENSITY",
    "SEA_LEVEL_PRESSURE",
    "SEA_LEVEL_SOUND",
    "MAX_ALTITUDE",
    "eas_from_tas",
    "tas_from_eas",
    "cas_from_tas",
    "tas_from_cas",
    "check_altitude",
    "Flight",
    "flight",
    "AIRSPEEDS",
]

KNOT = 1852.0 / 3600.0
"""One knot in m/s."""

SEA_LEVEL_DENSITY = 1.225
"""ρ₀, kg/m³ (ISA)."""

SEA_LEVEL_PRESSURE = 101325.0
"""p₀, Pa (ISA)."""

SEA_LEVEL_SOUND = 340.294
"""a₀, m/s (ISA, to the ICAO table's digits): the reference of calibrated airspeed."""

MAX_ALTITUDE = 20_000.0
"""Highest geopotential altitude aeroflex takes, m: the top of the lower stratosphere's isothermal layer."""

GAS_CONSTANT = 287.05287
"""Specific gas constant of dry air, J/(kg·K) (ICAO)."""

GAMMA = 1.4
"""Ratio of specific heats of air."""


def check_altitude(altitude, name: str = "altitude") -> np.ndarray:
    """Altitudes (m) as an array, refused in one line outside 0 … `MAX_ALTITUDE` or not finite."""
    h = np.asarray(altitude, dtype=float)
    if not np.isfinite(h).all() or (h < 0).any() or (h > MAX_ALTITUDE).any():
        shown = altitude if np.ndim(altitude) == 0 else f"{np.min(h):g} to {np.max(h):g}"
        raise ParameterError(f"{name} = {shown}: must be from 0 to {MAX_ALTITUDE:g} m (geopotential)")
    return h


@dataclass(frozen=True)
class Atmosphere(Result):
    """The air at one or more altitudes.

    Attributes
    ----------
    altitude : ndarray
        Geopotential altitude, m.
    temperature : ndarray
        K.
    pressure : ndarray
        Pa.
    density : ndarray
        kg/m³.
    speed_of_sound : ndarray
        m/s.
    delta_isa : float
        The temperature offset from ISA, K.
    """

    altitude: np.ndarray
    temperature: np.ndarray
    pressure: np.ndarray
    density: np.ndarray
    speed_of_sound: np.ndarray
    delta_isa: float = 0.0

    def mach(self, tas) -> np.ndarray:
        """The Mach number of a true airspeed (m/s)."""
        return np.asarray(tas, dtype=float) / self.speed_of_sound

    def to_pandas(self) -> pd.DataFrame:
        """One row per altitude: ``altitude`` (m), ``temperature`` (K), ``pressure`` (Pa), ``density``
        (kg/m³), ``speed_of_sound`` (m/s)."""
        names = ("altitude", "temperature", "pressure", "density", "speed_of_sound")
        return pd.DataFrame({name: np.atleast_1d(getattr(self, name)) for name in names})

    def to_dict(self) -> dict:
        """Each quantity as a float (one altitude) or a list."""

        def plain(value):
            array = np.asarray(value, dtype=float)
            return float(array) if array.ndim == 0 else array.tolist()

        return {
            "altitude": plain(self.altitude),
            "temperature": plain(self.temperature),
            "pressure": plain(self.pressure),
            "density": plain(self.density),
            "speed_of_sound": plain(self.speed_of_sound),
            "delta_isa": self.delta_isa,
        }


def isa(altitude, delta_isa: float = 0.0) -> Atmosphere:
    """The International Standard Atmosphere at geopotential altitudes (m, 0 to 20 km), with a temperature
    offset `delta_isa` (K) at the same pressure. `ambiance` (ICAO 1993) gives the standard day."""
    from ambiance import Atmosphere as Ambiance

    h = check_altitude(altitude)
    if not (math.isfinite(delta_isa) and -100.0 <= delta_isa <= 100.0):
        raise ParameterError(f"delta_isa = {delta_isa!r}: must be from -100 to 100 K")
    standard = Ambiance(Ambiance.geop2geom_height(np.atleast_1d(h)))
    shape = h.shape
    temperature = standard.temperature.reshape(shape) + delta_isa
    pressure = standard.pressure.reshape(shape)
    density = pressure / (GAS_CONSTANT * temperature)
    sound = np.sqrt(GAMMA * GAS_CONSTANT * temperature)
    return Atmosphere(h, temperature, pressure, density, sound, float(delta_isa))


def eas_from_tas(tas, air: Atmosphere) -> np.ndarray:
    """Equivalent airspeed (m/s) of a true airspeed: ``EAS = TAS √(ρ/ρ₀)``."""
    return np.asarray(tas, dtype=float) * np.sqrt(air.density / SEA_LEVEL_DENSITY)


def tas_from_eas(eas, air: Atmosphere) -> np.ndarray:
    """True airspeed (m/s) of an equivalent airspeed."""
    return np.asarray(eas, dtype=float) / np.sqrt(air.density / SEA_LEVEL_DENSITY)


def cas_from_tas(tas, air: Atmosphere) -> np.ndarray:
    """Calibrated airspeed (m/s) of a true airspeed, subsonic: the impact pressure
    ``q_c = p[(1 + 0.2 M²)^3.5 − 1]`` read at sea level, ``CAS = a₀ √(5[(q_c/p₀ + 1)^(2/7) − 1])``."""
    mach = air.mach(tas)
    impact = air.pressure * ((1 + 0.2 * mach**2) ** 3.5 - 1)
    return SEA_LEVEL_SOUND * np.sqrt(5 * ((impact / SEA_LEVEL_PRESSURE + 1) ** (2 / 7) - 1))


def tas_from_cas(cas, air: Atmosphere) -> np.ndarray:
    """True airspeed (m/s) of a calibrated airspeed (the inverse of `cas_from_tas`, subsonic)."""
    impact = SEA_LEVEL_PRESSURE * (
        (1 + 0.2 * (np.asarray(cas, dtype=float) / SEA_LEVEL_SOUND) ** 2) ** 3.5 - 1
    )
    mach = np.sqrt(5 * ((impact / air.pressure + 1) ** (2 / 7) - 1))
    return mach * air.speed_of_sound


AIRSPEEDS = ("tas", "eas", "cas", "mach")
"""How a flight condition's airspeed may be given: true, equivalent or calibrated airspeed (m/s), or Mach."""

MAX_FLIGHT_MACH = 0.95
"""Highest Mach number of a flight condition: the airspeed conversions here are subsonic."""


@dataclass(frozen=True)
class Flight(Result):
    """A flight condition: an altitude in the standard atmosphere and a true airspeed.

    Attributes
    ----------
    air : Atmosphere
        The ISA air at the altitude (one altitude).
    tas : float
        True airspeed, m/s.
    given : str
        How the airspeed was given (`AIRSPEEDS`).
    """

    air: Atmosphere
    tas: float
    given: str = "tas"

    @property
    def altitude(self) -> float:
        """m, geopotential."""
        return float(self.air.altitude)

    @property
    def density(self) -> float:
        """kg/m³."""
        return float(self.air.density)

    @property
    def eas(self) -> float:
        """Equivalent airspeed, m/s."""
        return float(eas_from_tas(self.tas, self.air))

    @property
    def cas(self) -> float:
        """Calibrated airspeed, m/s."""
        return float(cas_from_tas(self.tas, self.air))

    @property
    def mach(self) -> float:
        """Flight Mach number."""
        return float(self.air.mach(self.tas))

    def to_dict(self) -> dict:
        """``altitude`` (m), ``density`` (kg/m³), ``speed_of_sound``, ``tas``, ``eas``, ``cas`` (m/s), ``mach``
        and ``given``."""
        return {
            "altitude": self.altitude,
            "density": self.density,
            "speed_of_sound": float(self.air.speed_of_sound),
            "tas": self.tas,
            "eas": self.eas,
            "cas": self.cas,
            "mach": self.mach,
            "given": self.given,
        }

    def to_pandas(self) -> pd.DataFrame:
        """One row of `to_dict`."""
        return pd.DataFrame([self.to_dict()])

    def describe(self) -> str:
        """One line: where, and the airspeed as TAS, EAS, CAS and Mach."""
        return (
            f"flight at {self.altitude:g} m (ISA, air density {self.density:.6g} kg/m3): {self.tas:.6g} m/s TAS = "
            f"{self.eas:.6g} m/s EAS = {self.cas:.6g} m/s CAS, Mach {self.mach:.4g}"
        )


def flight(altitude: float = 0.0, *, delta_isa: float = 0.0, **airspeed: float) -> Flight:
    """The flight condition at a geopotential `altitude` (m) with one airspeed given as ``tas``, ``eas`` or
    ``cas`` (m/s) or ``mach``; subsonic (Mach at most 0.95)."""
    if len(airspeed) != 1 or next(iter(airspeed)) not in AIRSPEEDS:
        raise ParameterError(
            f"flight: give one airspeed as {', '.join(AIRSPEEDS)}, not {', '.join(airspeed) or 'none'}"
        )
    ((given, value),) = airspeed.items()
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ParameterError(f"{given} = {value!r}: must be a finite airspeed >= 0")
    air = isa(altitude, delta_isa)
    limit = {"mach": MAX_FLIGHT_MACH, "tas": MAX_FLIGHT_MACH * float(air.speed_of_sound)}
    limit["eas"] = float(eas_from_tas(limit["tas"], air))
    limit["cas"] = float(cas_from_tas(limit["tas"], air))
    if value > limit[given]:
        unit = "" if given == "mach" else " m/s"
        raise ParameterError(
            f"{given} = {value:g}: above Mach {MAX_FLIGHT_MACH:g} at {float(air.altitude):g} m ({limit[given]:.5g}{unit})"
        )
    convert = {
        "tas": lambda v: v,
        "eas": lambda v: float(tas_from_eas(v, air)),
        "cas": lambda v: float(tas_from_cas(v, air)),
        "mach": lambda v: v * float(air.speed_of_sound),
    }
    return Flight(air, float(convert[given](float(value))), given)
