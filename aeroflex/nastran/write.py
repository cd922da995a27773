"""An aeroflex wing written as a NASTRAN stick model: the deck that `aeroflex.nastran` reads back
(docs/nastran.md, "Writing a wing as a deck").

The elastic axis lies along the basic y axis from the root (y = 0) to the tip. x points aft, in the
flow's direction as NASTRAN's aerodynamics takes it, and z points up. Each element is a CBAR whose
section has E I2 = EI (vertical bending), G J = GJ and a chordwise bending and axial stiffness far above
both. The element's mass (ρ and I_w at its middle) goes half to each end as a CONM2 that carries its
offset −x_c (ahead of the axis, so toward −x) and its pitch inertia I_w about the span. The tip store
and the point masses are CONM2s at their own grids. The root is clamped; the units are SI.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import ParameterError
from ..core.limits import check_integer
from ..parameters import Parameters
from ..spanwise import Section, along_span

__all__ = ["stick_deck", "MAX_ELEMENTS", "STIFF"]

MAX_ELEMENTS = 10_000
"""Most bar elements of a written stick."""

STIFF = 1e6
"""How many times stiffer than the wing's bending and torsion the stick is in the motions the beam model
does not have (chordwise bending, extension)."""


def stick_deck(
    parameters: Parameters,
    elements: int = 40,
    *,
    lattice: bool = False,
    velocities=None,
    reduced_frequencies=None,
    modes: int = 8,
    sweep: float = 0.0,
) -> str:
    """The bulk data of `parameters`' wing as `elements` CBARs (grids at even spacing and at every
    point mass), its masses as CONM2s, clamped at the root (``SPC1`` set 1), in free field; with
    `lattice`, its planform as one CAERO1 of the parameter set's panels (a half model, ``SYMXZ = 1``,
    REFC its chord, RHOREF its air density) tied to every grid by a SPLINE2 along the elastic axis
    with the slopes and twist attached; with `velocities` (m/s) too, a SOL 145 of `modes` modes: one
    FLUTTER card (PK at density ratio 1 and the parameter set's Mach number) at those velocities, the
    forces at `reduced_frequencies` (MKAERO1, k = ω (REFC/2) / V). With `sweep` (rad, back positive)
    the same wing is swept: its grids, masses and spline axis given in a CORD2R (id 9) turned by the sweep
    about z, its panel's edges along that axis and its chords still along the flow.

    Returns
    -------
    str
        The deck's text: executive and case control, then the bulk data to ``ENDDATA``.
    """
    if not isinstance(parameters, Parameters):
        raise ParameterError(
            f"parameters = {parameters!r}: must be a Parameters (aeroflex.preset or load_toml)"
        )
    elements = check_integer("elements", elements, 1, MAX_ELEMENTS)
    w = parameters.wing
    y = np.union1d(np.linspace(0.0, w.l, elements + 1), [m.y for m in w.masses])
    middle = 0.5 * (y[:-1] + y[1:])
    length = np.diff(y)
    ei, gj, rho, i_w, x_c = (along_span(v, middle) for v in (w.EI, w.GJ, w.rho, w.I_w, w.x_c))
    big = STIFF * max(float(ei.max()), float(gj.max()))
    flutter = velocities is not None
    if flutter and not lattice:
        raise ParameterError(
            "velocities without lattice: a flutter deck needs its lifting surface (lattice=True)"
        )
    control = ["SOL 145", "CEND", "SPC = 1"] + (["METHOD = 10", "FMETHOD = 30"] if flutter else [])
    lines = [*control, "BEGIN BULK", "PARAM,COUPMASS,-1", "MAT1,1,1.,1.,,0."]
    cid = _swept_system(lines, sweep)
    lines += [f"GRID,{i + 1},{cid},0.,{float(yi)!r},0.,{cid}" for i, yi in enumerate(y)]
    for e in range(y.size - 1):
        lines.append(f"PBAR,{e + 1},1,{big!r},{big!r},{float(ei[e])!r},{float(gj[e])!r}")
        lines.append(f"CBAR,{e + 1},{e + 1},{e + 1},{e + 2},1.,0.,0.")
    conm2 = _Conm2(lines, cid)
    for e in range(y.size - 1):
        for grid in (e + 1, e + 2):
            half = 0.5 * length[e]
            conm2.add(grid, float(rho[e] * half), -float(x_c[e]), 0.0, 0.0, pitch=float(i_w[e] * half))
    for mass in (*w.store, *w.masses):
        grid = int(np.searchsorted(y, mass.y)) + 1
        conm2.add(
            grid,
            mass.mass,
            -mass.offset,
            mass.span_offset,
            mass.height,
            pitch=mass.inertia,
            roll=mass.roll_inertia,
            product=-mass.inertia_product,
        )
    lines.append("SPC1,1,123456,1")
    if lattice:
        lines += _lifting_surface(parameters, y.size, sweep)
    if flutter:
        lines += _flutter_cards(parameters, velocities, reduced_frequencies, modes)
    lines.append("ENDDATA")
    return "\n".join(lines) + "\n"


def _flutter_cards(parameters: Parameters, velocities, reduced_frequencies, modes: int) -> list[str]:
    """EIGRL, MKAERO1, FLFACT and FLUTTER of one PK analysis at density ratio 1."""
    if reduced_frequencies is None:
        raise ParameterError("velocities without reduced_frequencies: the MKAERO1 cards need them")
    mach = float(parameters.aero.mach)
    ks = [float(k) for k in np.atleast_1d(reduced_frequencies)]
    speeds = [float(v) for v in np.atleast_1d(velocities)]
    lines = [f"EIGRL,10,,,{check_integer('modes', modes, 1)}"]
    for start in range(0, len(ks), 8):
        lines.append(f"MKAERO1,{mach!r}\n," + ",".join(repr(k) for k in ks[start : start + 8]))
    lines += ["FLFACT,1,1.", f"FLFACT,2,{mach!r}", _free_list("FLFACT", 3, speeds), "FLUTTER,30,PK,1,2,3,L"]
    return lines


def _free_list(name: str, sid: int, values: list[float]) -> str:
    """A free-field card `name` of id `sid` and a list of values, continued every eight fields."""
    fields = [str(sid), *(repr(v) for v in values)]
    rows = [",".join(fields[i : i + 8]) for i in range(0, len(fields), 8)]
    return f"{name}," + "\n,".join(rows)


def _swept_system(lines: list[str], sweep: float) -> str:
    """The CORD2R of a sweep (its x along the section, y along the swept axis) appended to `lines`, and
    the CP/CD/CID field it gives (blank without a sweep)."""
    if not (math.isfinite(sweep) and abs(sweep) < math.radians(80)):
        raise ParameterError(f"sweep = {sweep!r} rad: must lie within ±80 degrees")
    if sweep == 0.0:
        return ""
    lines.append(f"CORD2R,9,,0.,0.,0.,0.,0.,1.\n,{math.cos(sweep)!r},{-math.sin(sweep)!r},0.")
    return "9"


def _lifting_surface(parameters: Parameters, grids: int, sweep: float) -> list[str]:
    """AERO, PAERO1, CAERO1, SET1 and SPLINE2 of a uniform wing's planform about its elastic axis at x = 0
    (swept by `sweep`: its edges along the swept axis, its chords along the flow)."""
    a = parameters.aero
    if isinstance(a.chord, Section) or isinstance(a.elastic_axis, Section):
        raise ParameterError(
            "lattice with a chord or elastic axis that varies along the span: not written yet"
        )
    chord, span = float(a.chord), parameters.wing.l
    lead = -0.5 * chord * (1 + float(a.elastic_axis))
    boxes = a.panels_chordwise * a.panels_spanwise
    c, s = math.cos(sweep), math.sin(sweep)
    root = (lead * c, -lead * s)
    tip = (root[0] + span * s, root[1] + span * c)
    return [
        f"AERO,0,,{chord!r},{float(a.air_density)!r},1",
        "PAERO1,1",
        f"CAERO1,1001,1,0,{a.panels_spanwise},{a.panels_chordwise},,,1",
        f",{root[0]!r},{root[1]!r},0.,{chord!r},{tip[0]!r},{tip[1]!r},0.,{chord!r}",
        f"SET1,1,1,THRU,{grids}",
        f"SPLINE2,2001,1001,1001,{1000 + boxes},1,0.,1.,{9 if sweep else 0}",
        ",0.,0.",
    ]


class _Conm2:
    """CONM2 cards appended to a deck's lines, numbered from 100001."""

    def __init__(self, lines: list[str], cid: str = ""):
        self.lines, self.count, self.cid = lines, 0, cid

    def add(
        self, grid: int, mass: float, x: float, y: float, z: float, *, pitch: float, roll=0.0, product=0.0
    ):
        """A mass at offset (x, y, z) from `grid` (basic axes), with inertias about its centre: `roll`
        about x (I11), `pitch` about y (I22) and the product I21 = ∫ x y dm (x aft)."""
        self.count += 1
        self.lines.append(
            f"CONM2,{100000 + self.count},{grid},{self.cid},{mass!r},{x!r},{y!r},{z!r},,+\n"
            f"+,{float(roll)!r},{float(product)!r},{float(pitch)!r},0.,0.,0."
        )
