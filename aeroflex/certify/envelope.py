"""Flutter clearance as CS-25.629 asks for it: the aeroelastic stability envelope over altitude, open and
closed loop and with failures (docs/clearance.md).

Given the design dive speed V_D (equivalent airspeed) and Mach number M_D, the envelope at an altitude h
is the lower of V_D and M_D a(h) as an equivalent airspeed; the wing must be free from flutter and
divergence up to `ENVELOPE_FACTOR` times it, and the critical mode (the one that flutters, or else the
least damped) must keep a damping of at least `aeroflex.core.limits.REQUIRED_DAMPING` (g ≤ −0.03 in
NASTRAN's sign, where a negative g is damped, as MIL-A-8870 asks) up to the envelope itself. Each altitude is one p-k sweep at its ISA density; under the
doublet lattice the sweep's Mach number is the flight Mach at every airspeed (`MatchedAerodynamics`), so
the flutter point found is matched. Strip theory is Mach-free, and a modal file's table is at its one Mach
number: both say so.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..analysis.matched import TABLE_MACH_LIMIT, MatchedAerodynamics, mach_nodes
from ..analysis.pk import FrequencyDomainModel, PkResult, frequency_domain, pk_flutter, with_controller
from ..core.atmosphere import check_altitude, eas_from_tas, isa, tas_from_eas
from ..core.errors import ParameterError
from ..core.limits import MAX_ALTITUDES, REQUIRED_DAMPING
from ..core.parallel import ExecutorSpec, map_points
from ..core.results import Result
from ..model import Model
from ..parameters import Parameters
from ..plotting.envelope import envelope_plot

__all__ = [
    "Failure",
    "failures_of",
    "EnvelopeCase",
    "Envelope",
    "envelope",
    "design_eas",
    "ENVELOPE_FACTOR",
    "DEFAULT_ALTITUDES",
    "SEARCH_FACTOR",
    "ROW_KEYS",
]

DEFAULT_ALTITUDES = (0.0, 2000.0, 4000.0, 6000.0, 8000.0, 10000.0, 12000.0)
"""Altitudes of an envelope unless given, m (ISA, geopotential)."""

ENVELOPE_FACTOR = 1.15
"""CS-25.629(b): free from flutter up to 1.15 V_D and 1.15 M_D."""

MIN_MACH = 0.01
"""Lowest M_D an envelope takes (3.4 m/s at sea level; below it the p-k sweep's airspeeds vanish)."""

SEARCH_FACTOR = 1.5
"""The p-k search runs to this multiple of the 1.15 boundary (or to the Mach tables' end, if lower)."""

ROW_KEYS = (
    "altitude",
    "flutter_tas",
    "flutter_eas",
    "flutter_mach",
    "margin",
    "mode",
    "frequency_hz",
    "kind",
    "boundary_eas",
    "boundary_tas",
    "design_tas",
    "search_eas",
    "damping_g",
    "damping_mode",
    "damped",
    "cleared",
)
"""The keys of one row of an envelope case (docs/cli.md, ``envelope --json``)."""

SERVO_KEYS = ("servo_bandwidth", "servo_damping", "servo_gain")
"""What a failed servo changes (`aeroflex.spanwise.Flap`)."""

FAILURE_KEYS = ("name", "law", "flap", *SERVO_KEYS, "free", "remove_mass", "set")


@dataclass(frozen=True)
class Failure:
    """A failure case: what changes in the parameter set.

    Parameters
    ----------
    name : str
    law_off : bool
        The control law off (its gains zero; the servos hold the flaps at zero).
    flap : str, optional
        The flap whose servo fails, to `servo_bandwidth` (rad/s), `servo_damping` and `servo_gain` (its
        static gain; 0: the flap no longer moves), or that is `free`.
    free : bool
        The flap `flap` free: without hinge stiffness or servo, it floats where its aerodynamic hinge
        moment vanishes (massless; the doublet lattice's hinge moments, `aeroflex.actuation.lattice.free_flaps`).
    remove_mass : int, optional
        The point mass lost, counted from 1 in the parameter set's ``masses``.
    overrides : mapping
        Parameters set as ``--set`` sets them (a fuel state, a stiffness lost).
    """

    name: str
    law_off: bool = False
    flap: str | None = None
    servo_bandwidth: float | None = None
    servo_damping: float | None = None
    servo_gain: float | None = None
    free: bool = False
    remove_mass: int | None = None
    overrides: Mapping[str, object] = field(default_factory=dict)

    def apply(self, parameters: Parameters) -> Parameters:
        """The parameter set with this failure."""
        values: dict = dict(self.overrides)
        if self.law_off:
            values |= dict(k1=0.0, k2=0.0, eps1=0.0, eps2=0.0)
        if self.free and not parameters.aero.doublet_lattice:
            raise ParameterError(
                f"failure {self.name!r}: free = true needs aerodynamics = 'dlm' (a free flap floats on the lattice's "
                "hinge moments)"
            )
        if self.flap is not None:
            values["flaps"] = self._servo_failed(parameters)
        if self.remove_mass is not None:
            masses = parameters.wing.masses
            if not 1 <= self.remove_mass <= len(masses):
                raise ParameterError(
                    f"failure {self.name!r}: remove_mass = {self.remove_mass}; the parameter set has "
                    f"{len(masses)} masses (counted from 1)"
                )
            values["masses"] = masses[: self.remove_mass - 1] + masses[self.remove_mass :]
        return parameters.replace(**values) if values else parameters

    @property
    def free_flaps(self) -> tuple[str, ...]:
        """The names of the flaps that this failure frees."""
        return (self.flap,) if self.free else ()

    def _servo_failed(self, parameters: Parameters) -> tuple:
        flaps = parameters.aero.flaps
        names = [f.name for f in flaps]
        if self.flap not in names:
            raise ParameterError(
                f"failure {self.name!r}: flap = {self.flap!r}; the parameter set's flaps are "
                f"{', '.join(names) or 'none'}"
            )
        changes = {key: getattr(self, key) for key in SERVO_KEYS if getattr(self, key) is not None}
        return tuple(dataclasses.replace(f, **changes) if f.name == self.flap else f for f in flaps)

    @classmethod
    def from_table(cls, table, where: str) -> Failure:
        """A failure from a ``[[failures]]`` table of a parameter file (docs/clearance.md)."""
        if not isinstance(table, dict):
            raise ParameterError(f"{where}: must be a table with name = ... and what fails")
        unknown = sorted(set(table) - set(FAILURE_KEYS))
        if unknown:
            raise ParameterError(f"{where}: unknown key {unknown[0]!r}; known: {', '.join(FAILURE_KEYS)}")
        name = table.get("name")
        if not isinstance(name, str) or not name.strip():
            raise ParameterError(f"{where}: needs name = a non-empty string")
        law = table.get("law")
        if law not in (None, "off"):
            raise ParameterError(f'{where}: law = {law!r}; the one failure of the law is law = "off"')
        servo = {key: table.get(key) for key in SERVO_KEYS}
        if any(v is not None for v in servo.values()) and "flap" not in table:
            raise ParameterError(f"{where}: {', '.join(SERVO_KEYS)} need flap = the flap's name")
        free = table.get("free", False)
        if not isinstance(free, bool):
            raise ParameterError(f"{where}: free = {free!r}; must be true or false")
        if free and ("flap" not in table or any(v is not None for v in servo.values())):
            raise ParameterError(
                f"{where}: free = true needs flap = the flap's name, and no {', '.join(SERVO_KEYS)} (a free flap has "
                "no servo)"
            )
        if "flap" in table and not isinstance(table["flap"], str):
            raise ParameterError(f"{where}: flap = {table['flap']!r}; must be a flap's name")
        mass = table.get("remove_mass")
        if mass is not None and (isinstance(mass, bool) or not isinstance(mass, int)):
            raise ParameterError(
                f"{where}: remove_mass = {mass!r}; must be an integer (the mass's number, from 1)"
            )
        overrides = table.get("set", {})
        if not isinstance(overrides, dict):
            raise ParameterError(f"{where}: set = {overrides!r}; must be a table of NAME = value")
        return cls(
            name.strip(),
            law == "off",
            table.get("flap"),
            free=free,
            remove_mass=mass,
            overrides=dict(overrides),
            **servo,
        )


def failures_of(tables: Sequence, source: str = "parameter file") -> tuple[Failure, ...]:
    """The failure cases of a parameter file's ``[[failures]]`` array of tables; names must differ."""
    if not isinstance(tables, list):
        raise ParameterError(f"{source}: failures must be an array of tables [[failures]]")
    failures = tuple(Failure.from_table(t, f"{source}: failures[{i + 1}]") for i, t in enumerate(tables))
    names = [f.name for f in failures]
    for name in names:
        if names.count(name) > 1 or name == NOMINAL:
            raise ParameterError(f"{source}: failure name {name!r} is used twice (or is the nominal case's)")
    return failures


NOMINAL = "nominal"
"""The name of the case without a failure."""


@dataclass(frozen=True, eq=False)
class EnvelopeCase(Result):
    """One case of an envelope (the nominal wing, or a failure) at every altitude.

    Attributes
    ----------
    name : str
    closed_loop : bool
        Whether a control law closed the loop (False: open loop, or no law to close).
    rows : tuple of dict
        One per altitude, keys `ROW_KEYS` (speeds m/s, frequency Hz; None where no instability lies below
        the search limit).
    sweeps : tuple of PkResult
        The p-k sweep of each altitude (its V-g-f: `PkResult.plot`).
    """

    name: str
    closed_loop: bool
    rows: tuple[dict, ...]
    sweeps: tuple[PkResult, ...]

    @property
    def cleared(self) -> bool:
        """Every altitude cleared."""
        return all(row["cleared"] for row in self.rows)

    def to_pandas(self) -> pd.DataFrame:
        """One row per altitude, the columns `ROW_KEYS`."""
        return pd.DataFrame(list(self.rows), columns=list(ROW_KEYS))

    def plot(self, ax=None, *, altitude: float | None = None):
        """The V-g-f diagram of the sweep at `altitude` (m; default the one of the lowest margin, or the
        first), with the 3 % line (`PkResult.plot`)."""
        if altitude is None:
            margins = [(r["margin"], i) for i, r in enumerate(self.rows) if r["margin"] is not None]
            index = min(margins)[1] if margins else 0
        else:
            found = [i for i, r in enumerate(self.rows) if r["altitude"] == altitude]
            if not found:
                known = ", ".join(f"{r['altitude']:g}" for r in self.rows)
                raise ParameterError(f"altitude = {altitude!r}: not one of the case's altitudes, {known} m")
            index = found[0]
        where = f"{self.name}, {self.rows[index]['altitude']:g} m (TAS)"
        return self.sweeps[index].plot(ax, title=f"V-g, {where}")

    def to_dict(self) -> dict:
        """``name``, ``cleared``, ``closed_loop`` and the ``rows``."""
        return {
            "name": self.name,
            "cleared": self.cleared,
            "closed_loop": self.closed_loop,
            "rows": list(self.rows),
        }


@dataclass(frozen=True, eq=False)
class Envelope(Result):
    """The aeroelastic stability envelope: every case at every altitude.

    Attributes
    ----------
    vd, md : float
        Design dive speed (EAS, m/s) and Mach number.
    factor : float
        The boundary's factor on them (`ENVELOPE_FACTOR`).
    damping_limit : float
        The damping g every mode keeps up to V_D / M_D (`REQUIRED_DAMPING`).
    cases : tuple of EnvelopeCase
    mach : str
        ``"matched"`` (the lattice at the flight Mach), ``"mach-free"`` (strip theory) or ``"table"`` (a
        modal file's table, at its one Mach number).
    closed_loop : bool
        Whether the cases were asked closed loop (each case says whether a law closed it).
    assumed : bool
        Whether V_D and M_D are assumed values (printed as such).
    """

    vd: float
    md: float
    factor: float
    damping_limit: float
    cases: tuple[EnvelopeCase, ...]
    mach: str
    closed_loop: bool
    assumed: bool = False

    @property
    def cleared(self) -> bool:
        """Every case cleared: the envelope is cleared only if every failure case clears it too."""
        return all(case.cleared for case in self.cases)

    def design_eas(self, altitudes) -> np.ndarray:
        """The envelope V_D / M_D as an equivalent airspeed at `altitudes` (m), m/s (`design_eas`)."""
        return design_eas(self.vd, self.md, isa(altitudes))

    @property
    def limiting(self) -> dict | None:
        """The lowest margin: ``case``, ``altitude`` and ``margin`` (None if no case has an instability)."""
        found = [(row["margin"], case.name, row["altitude"]) for case in self.cases for row in case.rows]
        found = [item for item in found if item[0] is not None]
        if not found:
            return None
        margin, name, altitude = min(found)
        return {"case": name, "altitude": altitude, "margin": margin}

    def to_pandas(self) -> pd.DataFrame:
        """Every case's rows, with a ``case`` column first."""
        frames = [case.to_pandas().assign(case=case.name) for case in self.cases]
        table = pd.concat(frames, ignore_index=True)
        return table[["case", *ROW_KEYS]]

    def to_dict(self) -> dict:
        """``vd``, ``md``, ``factor``, ``damping_limit``, ``mach``, ``closed_loop``, ``assumed``, ``cleared``,
        ``limiting`` and the ``cases`` (each ``{name, cleared, closed_loop, rows}``)."""
        return {
            "vd": self.vd,
            "md": self.md,
            "factor": self.factor,
            "damping_limit": self.damping_limit,
            "mach": self.mach,
            "closed_loop": self.closed_loop,
            "assumed": self.assumed,
            "cleared": self.cleared,
            "limiting": self.limiting,
            "cases": [case.to_dict() for case in self.cases],
        }

    def plot(self, ax=None, *, title: str | None = None):
        """The V–h diagram: the envelope, its 1.15 boundary and each case's flutter EAS against altitude,
        the altitudes where a mode's damping falls short marked (`aeroflex.plotting.envelope`)."""
        return envelope_plot(self, ax, title=title)


def design_eas(vd: float, md: float, air) -> np.ndarray:
    """The envelope V_D / M_D in an `aeroflex.core.atmosphere.Atmosphere`, EAS in m/s: the lower of V_D
    (EAS) and M_D a(h) as an equivalent airspeed."""
    return np.minimum(vd, eas_from_tas(md * air.speed_of_sound, air))


def envelope(
    source,
    *,
    vd: float,
    md: float,
    altitudes=DEFAULT_ALTITUDES,
    closed_loop: bool = True,
    failures: Sequence[Failure] = (),
    damping: float = REQUIRED_DAMPING,
    lowest: float = 0.0,
    order: int = 8,
    assumed: bool = False,
    executor: ExecutorSpec = None,
    progress: bool = False,
) -> Envelope:
    """The aeroelastic stability envelope of a parameter set (or a modal model in SI) at `altitudes` (m,
    geopotential) for V_D = `vd` (EAS, m/s) and M_D = `md`: the nominal case and each `failures` case,
    closed loop (the parameter set's law, through its flaps where it has them) unless `closed_loop` is
    False. The envelope starts at `lowest` (EAS, m/s; a stall speed, or where a law engages): a mode
    unstable there is an instability at `lowest`. Each (case, altitude) is one p-k sweep on `executor`,
    with a progress bar."""
    vd, md, altitudes = _check_envelope(vd, md, altitudes, damping)
    if not (isinstance(lowest, (int, float)) and 0.0 <= lowest < vd):
        raise ParameterError(
            f"lowest = {lowest!r}: must be an equivalent airspeed from 0 to below vd = {vd:g} m/s"
        )
    if not isinstance(source, Parameters):
        _check_modal(source, failures)
    cases = [(NOMINAL, source, ())] + [(f.name, f.apply(source), f.free_flaps) for f in failures]
    tasks = [
        _Task(name, params, order, closed_loop, float(h), vd, md, damping, float(lowest), free)
        for name, params, free in cases
        for h in altitudes
    ]
    points = map_points(_solve, tasks, executor=executor, progress=progress, desc="envelope points")
    count = len(altitudes)
    built = []
    for i, (name, *_) in enumerate(cases):
        chunk = points[i * count : (i + 1) * count]
        built.append(EnvelopeCase(name, chunk[0][2], tuple(p[0] for p in chunk), tuple(p[1] for p in chunk)))
    return Envelope(vd, md, ENVELOPE_FACTOR, damping, tuple(built), _mach_kind(source), closed_loop, assumed)


def _check_envelope(vd, md, altitudes, damping):
    if not (isinstance(vd, (int, float)) and math.isfinite(vd) and 1.0 <= vd <= 1000.0):
        raise ParameterError(f"vd = {vd!r}: must be an equivalent airspeed from 1 to 1000 m/s")
    top = TABLE_MACH_LIMIT / ENVELOPE_FACTOR
    if not (isinstance(md, (int, float)) and math.isfinite(md) and MIN_MACH <= md <= top):
        raise ParameterError(
            f"md = {md!r}: must be a Mach number from {MIN_MACH:g} to {top:.4g} "
            f"({ENVELOPE_FACTOR:g} M_D within the subsonic tables' {TABLE_MACH_LIMIT:g})"
        )
    if not (isinstance(damping, (int, float)) and 0.0 <= damping <= 1.0):
        raise ParameterError(f"damping = {damping!r}: must be a damping g from 0 to 1")
    h = np.atleast_1d(np.asarray(altitudes, dtype=float))
    if not 1 <= h.size <= MAX_ALTITUDES:
        raise ParameterError(f"altitudes: {h.size} given; must be from 1 to {MAX_ALTITUDES}")
    check_altitude(h, "altitudes")
    return float(vd), float(md), h


def _check_modal(model, failures) -> None:
    if getattr(model, "units", "SI") != "SI":
        raise ParameterError(
            f'modal model {model.source!r} is in its own units: the ISA air is in SI (say units = "SI" in its file)'
        )
    if failures:
        raise ParameterError(
            f"modal model {model.source!r}: failures change a parameter set; a modal file's arrays are fixed"
        )


def _mach_kind(source) -> str:
    if not isinstance(source, Parameters):
        return "table"
    return "matched" if source.aero.doublet_lattice else "mach-free"


@dataclass(frozen=True)
class _Task:
    name: str
    source: object
    order: int
    closed_loop: bool
    altitude: float
    vd: float
    md: float
    damping: float
    lowest: float
    free: tuple[str, ...] = ()


_AERO_CACHE: dict[str, tuple] = {}
"""Each process's frequency-domain models of the cases it has solved (a few, by content)."""


def _solve(task: _Task) -> tuple[dict, PkResult, bool]:
    """One (case, altitude): the row, the sweep and whether a law closed the loop."""
    air = isa(task.altitude)
    density, sound = float(air.density), float(air.speed_of_sound)
    build, closed = _case_aerodynamics(task.source, task.order, task.closed_loop, task.free)
    aero = build(density, sound)
    design_tas = float(tas_from_eas(design_eas(task.vd, task.md, air), air))
    boundary_tas = ENVELOPE_FACTOR * design_tas
    top = SEARCH_FACTOR * boundary_tas
    if isinstance(aero, MatchedAerodynamics):
        top = min(top, aero.speed_limit)
    sweep = pk_flutter(aero, (float(tas_from_eas(task.lowest, air)), top))
    return _row(task, air, sweep, design_tas, boundary_tas, top), sweep, closed


def _case_aerodynamics(source, order: int, closed_loop: bool, free: tuple[str, ...] = ()):
    """``(build, closed)``: ``build(density, sound)`` gives the case's frequency-domain model in that air,
    with the flaps `free` floating; `closed` says whether a law closes the loop. Built once per process
    and case."""
    key = hashlib.sha256(pickle.dumps((source, order, closed_loop, free))).hexdigest()
    if key not in _AERO_CACHE:
        if len(_AERO_CACHE) >= 8:
            _AERO_CACHE.pop(next(iter(_AERO_CACHE)))
        _AERO_CACHE[key] = _built(source, order, closed_loop, free)
    return _AERO_CACHE[key]


def _built(source, order: int, closed_loop: bool, free: tuple[str, ...]):
    closed = closed_loop and source.controller.active
    if not isinstance(source, Parameters):  # a modal model in SI: its table at its one Mach number
        base = with_controller(source) if closed else source.frequency_domain
        return (lambda density, sound: dataclasses.replace(base, air_density=density)), closed
    if not source.aero.doublet_lattice:
        if closed and source.aero.flaps:
            raise ParameterError(
                "flaps: the law flies through them in the envelope under the doublet lattice (aerodynamics = dlm); "
                "under strip theory give no flaps (the tip law) or the open loop"
            )
        return (lambda density, sound: _strip_model(source, order, closed, density)), closed
    root = _design_root(source, order) if closed and source.aero.flaps else None
    machs = mach_nodes(1.0)
    nodes = tuple(_lattice_node(source, order, float(m), closed, root, free) for m in machs)
    if root is not None and set(free) >= {f.name for f in source.aero.flaps}:
        closed = False  # the law has no flap left to move
    matched = MatchedAerodynamics.of(nodes, machs, 1.0)
    return (lambda density, sound: matched.at_density(density, sound)), closed


def _strip_model(parameters: Parameters, order: int, closed: bool, density: float) -> FrequencyDomainModel:
    """Strip theory (Mach-free) at an air density, closed by the tip law if `closed`."""
    model = Model.build(parameters.replace(air_density=density), order)
    return with_controller(model) if closed else frequency_domain(model)


def _design_root(parameters: Parameters, order: int) -> np.ndarray:
    """The flaps' steady root loads at the parameter set's own Mach number, which the law's static
    allocation inverts at every flight Mach (the law is the designer's, not rescheduled)."""
    from ..actuation.allocation import steady_root

    return steady_root(Model.build(parameters, order), parameters.aero.flaps)


def _lattice_node(
    parameters: Parameters, order: int, mach: float, closed: bool, root, free: tuple[str, ...] = ()
) -> FrequencyDomainModel:
    """The lattice at one Mach node: the wing closed through its flaps (allocation from `root`), or by
    the tip law where it has no flaps, or open; the flaps `free` floating."""
    from ..actuation.lattice import free_flaps, lattice_loop

    model = Model.build(parameters.replace(mach=mach), order)
    if root is not None:
        node = dataclasses.replace(lattice_loop(model), root=root)
        return free_flaps(model, node, free) if free else node
    node = free_flaps(model, frequency_domain(model), free) if free else frequency_domain(model)
    return with_controller(model, node) if closed else node


def _damping_at(sweep: PkResult, speed: float, mode: str | None) -> tuple[float, str]:
    """The damping g (NASTRAN's sign: negative is damped) at an airspeed of the critical mode, read
    linearly between the sweep's airspeeds: the flutter mode given, or else the mode least damped there."""
    g = sweep.damping
    values = []
    for j in range(g.shape[1]):
        column = g[:, j]
        finite = np.isfinite(column)
        values.append(
            float(np.interp(speed, sweep.airspeed[finite], column[finite])) if finite.any() else math.inf
        )
    critical = sweep.labels.index(mode) if mode in sweep.labels else int(np.argmax(values))
    return values[critical], sweep.labels[critical]


def _first(sweep: PkResult) -> dict | None:
    """The sweep's first instability, or a mode already unstable at its lowest airspeed (an instability
    there: the search cannot see where it began)."""
    unstable = np.flatnonzero(sweep.roots[0].real > 0)
    if unstable.size and sweep.speed_range[0] > 0:
        j = int(unstable[0])
        return {
            "kind": "flutter",
            "speed": float(sweep.airspeed[0]),
            "frequency": abs(sweep.roots[0, j].imag),
            "mode": sweep.labels[j],
        }
    return sweep.first


def _row(task: _Task, air, sweep: PkResult, design_tas: float, boundary_tas: float, top: float) -> dict:
    first = _first(sweep)
    to_eas = lambda tas: float(eas_from_tas(tas, air))  # noqa: E731
    boundary_eas = to_eas(boundary_tas)
    speed = None if first is None else float(first["speed"])
    flutter_mode = None if first is None or first["kind"] != "flutter" else first["mode"]
    damping, damping_mode = _damping_at(sweep, design_tas, flutter_mode)
    damped = damping <= -task.damping
    stable = (speed is None and top >= boundary_tas) or (speed is not None and speed >= boundary_tas)
    return {
        "altitude": task.altitude,
        "flutter_tas": speed,
        "flutter_eas": None if speed is None else to_eas(speed),
        "flutter_mach": None if speed is None else speed / float(air.speed_of_sound),
        "margin": None if speed is None else to_eas(speed) / boundary_eas - 1.0,
        "mode": None if first is None else first["mode"],
        "frequency_hz": None if first is None else float(first["frequency"]) / (2 * math.pi),
        "kind": None if first is None else first["kind"],
        "boundary_eas": boundary_eas,
        "boundary_tas": boundary_tas,
        "design_tas": design_tas,
        "search_eas": to_eas(top),
        "damping_g": damping if math.isfinite(damping) else None,
        "damping_mode": damping_mode,
        "damped": bool(damped),
        "cleared": bool(stable and damped),
    }
