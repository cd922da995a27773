"""Section properties that vary along the span, masses and flaps along it (docs/model.md, "Real wings";
docs/aerodynamics.md, "Flaps").

A property of the wing may be a `Section`: values at stations y from the root (0) to the tip (l),
interpolated linearly or held constant over each segment at its inboard value. A `PointMass` is an
engine, a pod or a store at a station: its mass, its inertia about its own centre of mass and that
centre's offset from the elastic axis (signed as x_c). Both enter every integral of the weak form; the
quadrature breaks at the stations (`aeroflex.structure.assembly`), so it stays exact. A `Flap` is a
trailing-edge flap over a span range, its hinge at Theodorsen's c = 1 − 2c_f semichords aft of mid-chord
(θ_h = arccos(−c) in Glauert's angle); a deflection δ is positive trailing edge down, which adds lift.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .core.errors import ParameterError

__all__ = [
    "Section",
    "PointMass",
    "Flap",
    "flap_named",
    "check_flaps",
    "MAX_FLAPS",
    "CHORD_FRACTIONS",
    "SERVO_FIELDS",
    "SERVO_BANDWIDTH",
    "SERVO_DAMPING",
    "INTERPOLATIONS",
    "MAX_STATIONS",
    "MAX_MASSES",
    "along_span",
    "lowest",
    "highest",
    "root_slope",
    "check_section",
    "check_masses",
    "breakpoints",
]

INTERPOLATIONS = ("linear", "constant")
"""How a `Section` fills the span between stations: linearly, or with each segment's inboard value."""

MAX_STATIONS = 4000
"""Most stations of one table: the quadrature has a few points per segment and every property table
adds its stations."""

MAX_MASSES = 1000
"""Most point masses along the span."""

MASS_KEYS = ("y", "mass", "inertia", "offset", "span_offset", "height", "roll_inertia", "inertia_product")
"""The fields of a `PointMass`, as a parameter file's ``[[masses]]`` names them."""

MAX_FLAPS = 64
"""Most flaps of one wing."""

CHORD_FRACTIONS = (1e-3, 1 - 1e-3)

SERVO_BANDWIDTH = 2 * math.pi * 30.0
"""The servo's natural frequency where a flap gives none, rad/s (30 Hz): an assumed value."""
SERVO_DAMPING = 0.7
"""The servo's damping ratio where a flap gives none: an assumed value."""
SERVO_FIELDS = {
    "servo_bandwidth": ("rad/s", 1e-2, 1e5),
    "servo_damping": ("", 1e-3, 10.0),
    "servo_gain": ("", 0.0, 10.0),
    "max_deflection": ("rad", 1e-9, math.pi / 2),
    "max_rate": ("rad/s", 1e-9, 1e4),
    "max_hinge_moment": ("N m", 1e-9, 1e12),
}
"""The optional servo and limit fields of a flap: unit and the allowed range (None: the default servo,
or no limit)."""
"""The chord fractions a flap may have: nearer 0 or 1 the hinge angle arccos(2c_f − 1) is lost in round-off
(a flap of 1e-300 of the chord would print a lift slope of 2e-16 per rad, π's round-off)."""


@dataclass(frozen=True, eq=False)
class Section:
    """A section property tabulated along the span.

    Parameters
    ----------
    y : array_like, shape (S,)
        Stations, m from the root: strictly increasing from 0 to the span l.
    values : array_like, shape (S,)
        The property at the stations, in its SI unit.
    interpolation : {"linear", "constant"}
        Linear between stations, or each segment ``[y_i, y_{i+1})`` at its inboard value ``values[i]``
        (the last value then only closes the table).
    """

    y: np.ndarray
    values: np.ndarray
    interpolation: str = "linear"

    def __post_init__(self):
        for key in ("y", "values"):  # arrays where they are numbers; `check_section` says what is wrong
            data = getattr(self, key)
            try:  # complex values stay complex (complex-step derivatives)
                if _has_booleans(data):
                    raise TypeError
                array = np.asarray(data, dtype=complex if np.iscomplexobj(data) else float)
            except (TypeError, ValueError, OverflowError):
                array = np.asarray(data, dtype=object)  # not numbers: `check_section` says so
            object.__setattr__(self, key, array)

    def __call__(self, y) -> np.ndarray:
        """The property at span positions `y` (m), an array of their shape."""
        y = np.asarray(y, dtype=float)
        if self.interpolation == "linear":
            return np.interp(y, self.y, self.values)
        segment = np.clip(np.searchsorted(self.y, y, side="right") - 1, 0, self.y.size - 2)
        return self.values[segment]

    def scaled(self, factor: float) -> Section:
        """The same table with every value times `factor`."""
        return Section(self.y, self.values * factor, self.interpolation)

    def __mul__(self, factor: float) -> Section:
        return self.scaled(factor)

    __rmul__ = __mul__

    @property
    def is_constant(self) -> bool:
        """Every value the table takes along the span is the same (with ``"constant"`` interpolation the
        last value only closes the table)."""
        used = self.values if self.interpolation == "linear" else self.values[:-1]
        return bool(np.all(used == used[0]))

    @property
    def mean(self) -> float:
        """The average along the span, ∫ value dy / l (exact for both interpolations)."""
        widths = np.diff(self.y)
        if self.interpolation == "linear":
            total = np.sum(0.5 * (self.values[1:] + self.values[:-1]) * widths)
        else:
            total = np.sum(self.values[:-1] * widths)
        return float(total / (self.y[-1] - self.y[0]))

    @property
    def extremes(self) -> tuple[float, float]:
        """Smallest and largest value."""
        return float(np.min(self.values.real)), float(np.max(self.values.real))

    def json_data(self) -> dict:
        """``y``, ``values`` and ``interpolation``, strict-JSON-ready."""
        return {"y": self.y.tolist(), "values": self.values.tolist(), "interpolation": self.interpolation}

    def __repr__(self) -> str:
        try:
            low, high = self.extremes
        except (TypeError, ValueError, AttributeError):
            return "Section(not a table of numbers)"
        return f"Section({np.size(self.y)} stations, {self.interpolation}, {low:g} to {high:g})"


@dataclass(frozen=True)
class PointMass:
    """A mass at a station of the span: an engine, a pod, a store, a rigid body attached there.

    The beam's section at `y` carries it rigidly: its centre of mass sits `offset` ahead of the elastic
    axis, `span_offset` outboard of the station and `height` above it, and it turns with the section's
    twist (pitch, about the span) and bending slope (roll, about the chord). The inertias are about its
    own centre of mass; the third axis's (yaw) and the products with it do not enter: the beam has no
    in-plane rotation (docs/model.md, "Real wings").

    Parameters
    ----------
    y : float
        Station where it is attached, m from the root (0 < y <= l).
    mass : float
        kg.
    inertia : float
        Moment of inertia about its spanwise axis (pitch), kg·m², as the tip store's J_s.
    offset : float
        Its centre of mass ahead of the elastic axis, m, signed as x_c.
    span_offset : float
        Its centre of mass outboard of the station, m (negative: inboard); it may reach past the tip,
        within one span l of the station.
    height : float
        Its centre of mass above the elastic axis, m (negative: below, as an underwing engine), within
        one span l.
    roll_inertia : float
        Moment of inertia about its chordwise axis (roll), kg·m².
    inertia_product : float
        ``∫ x y dm`` over the body, kg·m², x forward and y outboard from its centre of mass: couples
        roll and pitch; ``inertia_product² <= inertia · roll_inertia``.
    """

    y: float
    mass: float
    inertia: float = 0.0
    offset: float = 0.0
    span_offset: float = 0.0
    height: float = 0.0
    roll_inertia: float = 0.0
    inertia_product: float = 0.0

    @property
    def inertia_about_axis(self) -> float:
        """Moment of inertia in pitch about the elastic axis, J + m (x² + z²), kg·m²."""
        return self.inertia + self.mass * (self.offset**2 + self.height**2)

    @property
    def roll_inertia_about_axis(self) -> float:
        """Moment of inertia in roll about the station's chordwise axis on the elastic axis, without the
        lever of `span_offset` (that enters with the translation): I_xx + m z², kg·m²."""
        return self.roll_inertia + self.mass * self.height**2


@dataclass(frozen=True)
class Flap:
    """A trailing-edge flap.

    Parameters
    ----------
    name : str
        Its name (letters, digits, ``_`` and ``-``).
    y1, y2 : float
        The span it covers, m from the root (0 <= y1 < y2 <= l).
    chord_fraction : float
        Its chord over the local chord, in (0, 1).
    servo_bandwidth, servo_damping : float, optional
        The natural frequency (rad/s) and damping ratio of its second-order servo; default
        `SERVO_BANDWIDTH` and `SERVO_DAMPING`, assumed values.
    servo_gain : float, optional
        The servo's static gain, deflection per command (default 1; 0: a servo that no longer moves the
        flap, a failure case).
    max_deflection, max_rate, max_hinge_moment : float, optional
        Its limits: rad, rad/s and N·m (None: none).
    """

    name: str
    y1: float
    y2: float
    chord_fraction: float
    servo_bandwidth: float | None = None
    servo_damping: float | None = None
    servo_gain: float | None = None
    max_deflection: float | None = None
    max_rate: float | None = None
    max_hinge_moment: float | None = None

    def __post_init__(self):
        if not re.fullmatch(r"[^\W\d_][\w-]{0,31}", str(self.name)):
            raise ParameterError(
                f"flap name {self.name!r}: a letter, then up to 31 letters, digits, '_' or '-'"
            )
        for key in ("y1", "y2", "chord_fraction"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ParameterError(f"flap {self.name}: {key} = {value!r} must be a finite number")
        low, high = CHORD_FRACTIONS
        if not low <= self.chord_fraction <= high:
            raise ParameterError(
                f"flap {self.name}: chord_fraction = {self.chord_fraction!r}; must lie in (0, 1), from {low:g} "
                f"to {high:g}"
            )
        if not 0 <= self.y1 < self.y2:
            raise ParameterError(f"flap {self.name}: span {self.y1:g} to {self.y2:g} m; need 0 <= y1 < y2")
        for key, (unit, low, high) in SERVO_FIELDS.items():
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
                raise ParameterError(
                    f"flap {self.name}: {key} = {value!r}; must be a number from {low:.10g} to {high:.10g} {unit}".rstrip()
                )

    @property
    def servo(self) -> tuple[float, float, bool]:
        """``(bandwidth, damping, assumed)``: the servo's natural frequency (rad/s) and damping ratio,
        and whether either is the assumed default."""
        assumed = self.servo_bandwidth is None or self.servo_damping is None
        bandwidth = SERVO_BANDWIDTH if self.servo_bandwidth is None else float(self.servo_bandwidth)
        damping = SERVO_DAMPING if self.servo_damping is None else float(self.servo_damping)
        return bandwidth, damping, assumed

    @property
    def limits(self) -> dict[str, float | None]:
        """``deflection`` (rad), ``rate`` (rad/s) and ``hinge_moment`` (N·m): the limits, None where none."""
        return {
            "deflection": self.max_deflection,
            "rate": self.max_rate,
            "hinge_moment": self.max_hinge_moment,
        }

    @property
    def hinge(self) -> float:
        """Theodorsen's c: the hinge in semichords aft of mid-chord, 1 − 2 c_f."""
        return 1.0 - 2.0 * self.chord_fraction

    @property
    def hinge_angle(self) -> float:
        """θ_h = arccos(−c), rad: the hinge in Glauert's angle from the leading edge."""
        return math.acos(-self.hinge)

    @property
    def lift_derivative(self) -> float:
        """C_Lδ = 2(π − θ_h + sin θ_h) per rad (thin-aerofoil theory; 2 T₁₀ in Theodorsen's notation)."""
        theta = self.hinge_angle
        return 2.0 * (math.pi - theta + math.sin(theta))

    @property
    def moment_derivative(self) -> float:
        """C_Mδ about the quarter chord (the aerodynamic centre), nose up per rad:
        −½ sin θ_h (1 − cos θ_h)."""
        theta = self.hinge_angle
        return -0.5 * math.sin(theta) * (1.0 - math.cos(theta))

    def json_data(self) -> dict:
        """``name``, ``y1``, ``y2``, ``chord_fraction``, the steady ``lift_derivative`` and
        ``moment_derivative`` (per rad), the ``servo_bandwidth`` (rad/s), ``servo_damping`` and ``servo_gain`` with
        ``servo_assumed``, and ``max_deflection``, ``max_rate``, ``max_hinge_moment`` (null: none)."""
        bandwidth, damping, assumed = self.servo
        return {
            "name": self.name,
            "y1": self.y1,
            "y2": self.y2,
            "chord_fraction": self.chord_fraction,
            "lift_derivative": self.lift_derivative,
            "moment_derivative": self.moment_derivative,
            "servo_bandwidth": bandwidth,
            "servo_damping": damping,
            "servo_gain": 1.0 if self.servo_gain is None else float(self.servo_gain),
            "servo_assumed": assumed,
            "max_deflection": self.max_deflection,
            "max_rate": self.max_rate,
            "max_hinge_moment": self.max_hinge_moment,
        }


def flap_named(flaps, name: str, label: str = "flap", hint: str = "") -> Flap:
    """The flap of `flaps` called `name`, or one line naming `label`, the value, the flaps there are and
    the `hint`."""
    for flap in flaps:
        if flap.name == name:
            return flap
    names = ", ".join(f.name for f in flaps) or "none"
    raise ParameterError(f"{label} {name!r}: not a flap of the parameter set (its flaps: {names}){hint}")


def _listed(value, name: str, single: type, most: int, what: str) -> list:
    """`value` (one `single` or mapping, or a list of them) as a list of at most `most` entries, or one
    line naming the parameter `name`."""
    if isinstance(value, (single, dict)):
        value = [value]
    if isinstance(value, (str, bytes)):  # a word is not a list of its letters
        raise ParameterError(f"parameter {name} = {value!r}: must be a list of {what}")
    try:
        entries = list(value)
    except TypeError:
        raise ParameterError(f"parameter {name} = {value!r}: must be a list of {what}") from None
    if len(entries) > most:
        raise ParameterError(f"parameter {name}: {len(entries)} {what}; at most {most}")
    return entries


def check_flaps(flaps, span: float) -> tuple[Flap, ...]:
    """`flaps` (flaps or mappings with ``name``, ``y1``, ``y2``, ``chord_fraction``) as a tuple of `Flap`,
    or one line: each within the span l (m), names distinct, spans not overlapping."""
    entries = _listed(flaps, "flaps", Flap, MAX_FLAPS, "flaps")
    flaps = []
    for i, entry in enumerate(entries):
        if isinstance(entry, dict):
            keys = {"name", "y1", "y2", "chord_fraction"}
            if not keys <= set(entry) <= keys | set(SERVO_FIELDS):
                raise ParameterError(
                    f"parameter flaps[{i}]: keys {', '.join(sorted(entry)) or 'none'}; a flap has name, y1, y2 and "
                    f"chord_fraction, and may have {', '.join(SERVO_FIELDS)}"
                )
            entry = Flap(**entry)
        if not isinstance(entry, Flap):
            raise ParameterError(f"parameter flaps[{i}] = {entry!r}: must be a Flap or a table [[flaps]]")
        flaps.append(entry)
    flaps = tuple(flaps)
    for flap in flaps:
        if flap.y2 > span * (1 + 1e-12):
            raise ParameterError(
                f"flap {flap.name}: span {flap.y1:g} to {flap.y2:g} m leaves the wing (l = {span:g} m)"
            )
    names = [f.name for f in flaps]
    if len(set(names)) != len(names):
        raise ParameterError(
            f"flaps: the name {next(n for n in names if names.count(n) > 1)!r} is given twice"
        )
    ordered = sorted(flaps, key=lambda f: f.y1)
    for left, right in zip(ordered, ordered[1:]):
        if right.y1 < left.y2:
            raise ParameterError(
                f"flaps {left.name} ({left.y1:g} to {left.y2:g} m) and {right.name} ({right.y1:g} to {right.y2:g} m) "
                "overlap"
            )
    return flaps


def along_span(value, y) -> np.ndarray:
    """A property (a number or a `Section`) at span positions `y` (m), an array of their shape."""
    if isinstance(value, Section):
        return value(y)
    return np.full(np.shape(y), value, dtype=np.result_type(value, float))


def lowest(value) -> float:
    """A number, or a `Section`'s smallest value."""
    return value.extremes[0] if isinstance(value, Section) else value


def highest(value) -> float:
    """A number, or a `Section`'s largest value."""
    return value.extremes[1] if isinstance(value, Section) else value


def root_slope(value) -> float:
    """d/dy of a property at the root (per m): 0 for a number and a ``"constant"`` table, the first
    segment's slope for a ``"linear"`` one."""
    if not isinstance(value, Section) or value.interpolation == "constant":
        return 0.0
    return (value.values[1] - value.values[0]) / (value.y[1] - value.y[0])


def breakpoints(values: Sequence, span: float) -> np.ndarray:
    """0, l and every station of the `Section` among `values`, sorted and unique (m)."""
    stations = [np.array([0.0, span])] + [v.y for v in values if isinstance(v, Section)]
    return np.unique(np.concatenate(stations))


def _has_booleans(data) -> bool:
    """Whether a table holds true or false, which NumPy would read as 1 and 0."""
    return any(isinstance(v, (bool, np.bool_)) for v in np.asarray(data, dtype=object).ravel())


def _array(name: str, key: str, data) -> np.ndarray:
    if _has_booleans(data):
        raise ParameterError(f"parameter {name}: the table's {key} must be numbers, not true or false")
    try:
        array = np.array(data, dtype=float)  # a copy: the checked table owns its arrays
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"parameter {name}: the table's {key} must be numbers") from None
    if array.ndim != 1:
        raise ParameterError(
            f"parameter {name}: the table's {key} must be a list of numbers, not {array.ndim}-D"
        )
    return array


def check_section(
    name: str, section: Section, span: float, check_value: Callable[[str, float], float]
) -> Section:
    """`section` with float arrays, or one line naming the property `name` (and the station where a
    value is wrong) unless its stations rise strictly from 0 to `span` (m), the arrays have one length
    of 2 to `MAX_STATIONS`, and every value passes `check_value` (the scalar's limits)."""
    if section.interpolation not in INTERPOLATIONS:
        raise ParameterError(
            f"parameter {name}: interpolation = {section.interpolation!r}; must be one of {', '.join(INTERPOLATIONS)}"
        )
    y, values = _array(name, "y", section.y), _array(name, "values", section.values)
    if y.size != values.size:
        raise ParameterError(
            f"parameter {name}: {values.size} values at {y.size} stations y; one per station"
        )
    if not 2 <= y.size <= MAX_STATIONS:
        raise ParameterError(f"parameter {name}: {y.size} stations; a table has 2 to {MAX_STATIONS}")
    if not np.isfinite(y).all():
        raise ParameterError(f"parameter {name}: station y = {float(y[~np.isfinite(y)][0])!r} is not finite")
    if y[0] != 0 or not math.isclose(y[-1], span, rel_tol=1e-12, abs_tol=0.0):
        raise ParameterError(
            f"parameter {name}: stations from y = {y[0]:g} to {y[-1]:g} m; they must run from 0 to l = {span:g} m"
        )
    steps = np.diff(y)
    if not (steps > 0).all():
        i = int(np.argmax(steps <= 0)) + 1
        raise ParameterError(
            f"parameter {name}: station {i} (y = {y[i]:g} m) does not lie beyond the one before it"
        )
    y[-1] = span
    checked = []
    for i, value in enumerate(values):
        try:
            checked.append(check_value(name, float(value)))
        except ParameterError as exc:
            raise ParameterError(f"{exc} (station {i}, y = {y[i]:g} m)") from None
    y.setflags(write=False)
    values = np.array(checked)
    values.setflags(write=False)
    return Section(y, values, section.interpolation)


def check_masses(masses, span: float, check_value: Callable[[str, float], float]) -> tuple[PointMass, ...]:
    """`masses` (point masses or mappings of `PointMass`'s fields, ``y`` and ``mass`` at least) as a
    tuple of `PointMass`, or one line naming the mass: each lies in (0, l], its mass and inertias >= 0,
    its inertia product within them, and every value passes `check_value`."""
    entries = _listed(masses, "masses", PointMass, MAX_MASSES, "point masses")
    out = []
    for i, entry in enumerate(entries):
        label = f"masses[{i}]"
        if isinstance(entry, dict):
            unknown = set(entry) - set(MASS_KEYS)
            if unknown or not {"y", "mass"} <= set(entry):
                raise ParameterError(
                    f"parameter {label}: keys {', '.join(sorted(entry))}; a mass has y and mass, and may have "
                    f"{', '.join(MASS_KEYS[2:])}"
                )
            entry = PointMass(**entry)
        if not isinstance(entry, PointMass):
            raise ParameterError(
                f"parameter {label} = {entry!r}: must be a PointMass or a table with y and mass"
            )
        numbers = {key: check_value(f"{label}.{key}", getattr(entry, key)) for key in MASS_KEYS}
        if not 0 < numbers["y"] <= span:
            raise ParameterError(
                f"parameter {label}.y = {numbers['y']:g} m: a mass lies in (0, l = {span:g} m]"
            )
        for key in ("mass", "inertia", "roll_inertia"):
            if numbers[key] < 0:
                raise ParameterError(f"parameter {label}.{key} = {numbers[key]:g}: must be >= 0")
        for key in ("span_offset", "height"):
            if abs(numbers[key]) > span:
                raise ParameterError(
                    f"parameter {label}.{key} = {numbers[key]:g} m: a body's centre lies within one span "
                    f"(l = {span:g} m) of its station"
                )
        bound = math.sqrt(numbers["inertia"] * numbers["roll_inertia"])
        if abs(numbers["inertia_product"]) > bound:
            raise ParameterError(
                f"parameter {label}.inertia_product = {numbers['inertia_product']:g} kg m2: a body's lies within "
                f"±sqrt(inertia · roll_inertia) = ±{bound:g} kg m2"
            )
        out.append(PointMass(**numbers))
    return tuple(out)
