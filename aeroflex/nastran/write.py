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


def stick_deck(parameters: Parameters, elements: int = 40, *, lattice: bool = False) -> str:
    """The bulk data of `parameters`' wing as `elements` CBARs (grids at even spacing and at every
    point mass), its masses as CONM2s, clamped at the root (``SPC1`` set 1), in free field; with
    `lattice`, its planform as one CAERO1 of the parameter set's panels (a half model, ``SYMXZ = 1``,
    REFC its chord, RHOREF its air density) tied to every grid by a SPLINE2 along the elastic axis
    with the slopes and twist attached.

    Returns
    -------
    str
        The deck's text, ``BEGIN BULK`` to ``ENDDATA``.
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
    lines = ["BEGIN BULK", "PARAM,COUPMASS,-1", "MAT1,1,1.,1.,,0."]
    lines += [f"GRID,{i + 1},,0.,{float(yi)!r},0." for i, yi in enumerate(y)]
    for e in range(y.size - 1):
        lines.append(f"PBAR,{e + 1},1,{big!r},{big!r},{float(ei[e])!r},{float(gj[e])!r}")
        lines.append(f"CBAR,{e + 1},{e + 1},{e + 1},{e + 2},1.,0.,0.")
    conm2 = _Conm2(lines)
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
        lines += _lifting_surface(parameters, y.size)
    lines.append("ENDDATA")
    return "\n".join(lines) + "\n"


def _lifting_surface(parameters: Parameters, grids: int) -> list[str]:
    """AERO, PAERO1, CAERO1, SET1 and SPLINE2 of a uniform wing's planform about its elastic axis at x = 0."""
    a = parameters.aero
    if isinstance(a.chord, Section) or isinstance(a.elastic_axis, Section):
        raise ParameterError(
            "lattice with a chord or elastic axis that varies along the span: not written yet"
        )
    chord, span = float(a.chord), parameters.wing.l
    lead = -0.5 * chord * (1 + float(a.elastic_axis))
    boxes = a.panels_chordwise * a.panels_spanwise
    return [
        f"AERO,0,,{chord!r},{float(a.air_density)!r},1",
        "PAERO1,1",
        f"CAERO1,1001,1,0,{a.panels_spanwise},{a.panels_chordwise},,,1",
        f",{lead!r},0.,0.,{chord!r},{lead!r},{span!r},0.,{chord!r}",
        f"SET1,1,1,THRU,{grids}",
        f"SPLINE2,2001,1001,1001,{1000 + boxes},1,0.,1.,0",
        ",0.,0.",
    ]


class _Conm2:
    """CONM2 cards appended to a deck's lines, numbered from 100001."""

    def __init__(self, lines: list[str]):
        self.lines, self.count = lines, 0

    def add(
        self, grid: int, mass: float, x: float, y: float, z: float, *, pitch: float, roll=0.0, product=0.0
    ):
        """A mass at offset (x, y, z) from `grid` (basic axes), with inertias about its centre: `roll`
        about x (I11), `pitch` about y (I22) and the product I21 = ∫ x y dm (x aft)."""
        self.count += 1
        self.lines.append(
            f"CONM2,{100000 + self.count},{grid},,{mass!r},{x!r},{y!r},{z!r},,+\n"
            f"+,{float(roll)!r},{float(product)!r},{float(pitch)!r},0.,0.,0."
        )
