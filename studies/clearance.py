"""Flutter clearance as CS-25.629 asks for it: the Goland wing under the doublet lattice over altitude,
open loop, with the paper's law through the aileron, and with the aileron's servo failed."""

from __future__ import annotations

import dataclasses

import numpy as np

from aeroflex import preset
from aeroflex.certify.envelope import Failure, envelope
from aeroflex.reporting.page import Page

from .flaps import AILERON, LAW

TITLE = "Flutter clearance: the CS-25.629 envelope over altitude"

VD, MD = 125.0, 0.55
"""The design dive speed (EAS, m/s) and Mach number: assumed values, chosen for this page."""

LOWEST = 80.0
"""The envelope's lowest speed, EAS in m/s (assumed): the law through the aileron, whose static allocation
grows as 1/q, is engaged above it (below about 60 m/s EAS at 6 km it destabilizes the torsion mode)."""

ALTITUDES = {False: np.linspace(0.0, 12000.0, 4), True: np.array([0.0, 8000.0])}
"""The altitudes (m), full and quick configuration."""

PANELS = {False: (8, 16), True: (4, 8)}
"""The lattice (chordwise × spanwise per half), full and quick configuration."""

ORDER = 6
"""Basis functions per field: at 4 km the flutter EAS is within 1e-7 (open loop) and 5e-6 (the law through
the aileron) of N = 10's."""


def run(page: Page) -> None:
    cfg = page.config
    chordwise, spanwise = PANELS[cfg.quick]
    flap = dataclasses.replace(AILERON, max_deflection=None, max_rate=None, max_hinge_moment=None)
    params = preset("goland").replace(
        aerodynamics="dlm", panels_chordwise=chordwise, panels_spanwise=spanwise, flaps=[flap], **LAW
    )
    page.config = dataclasses.replace(cfg, parameters=params, order=ORDER)
    slow = Failure("servo at a fifth of its bandwidth", flap=flap.name, servo_bandwidth=flap.servo[0] / 5)
    options = dict(vd=VD, md=MD, altitudes=ALTITUDES[cfg.quick], order=ORDER, lowest=LOWEST, assumed=True)
    opened = envelope(params, closed_loop=False, **options)
    closed = envelope(params, failures=[slow], **options)
    page.text(
        f"The Goland wing under the doublet lattice ({chordwise} × {spanwise} panels per half), its Mach number "
        f"the flight Mach at every airspeed of each altitude's p-k sweep (matched, the lattice's forces read "
        f"between Mach numbers 0.05 apart: docs/clearance.md). **V_D = {VD:g} m/s EAS and M_D = {MD:g} are assumed "
        f"values**, as is the envelope's lowest speed, {LOWEST:g} m/s EAS, above which the law is engaged (its "
        "static allocation grows as 1/q: below about 60 m/s EAS at 6 km it destabilizes the torsion mode). The "
        "wing must be free from flutter and divergence up to 1.15 V_D and 1.15 M_D, and the critical mode (the one "
        "that flutters, or else the least damped) must keep a damping g ≤ −0.03 up to V_D (the 3 % of "
        "MIL-A-8870). Three cases: the wing open loop, the paper's law through the outboard aileron and its "
        "30 Hz servo (k1 = k2 = 3000), and the same with the servo failed to a fifth of its bandwidth."
    )
    names = ("open loop", "the law through the aileron", closed.cases[1].name)
    cases = tuple(
        dataclasses.replace(case, name=name) for case, name in zip((opened.cases[0], *closed.cases), names)
    )
    every = dataclasses.replace(closed, cases=cases)
    columns = [
        "case",
        "altitude",
        "flutter_eas",
        "flutter_tas",
        "flutter_mach",
        "kind",
        "mode",
        "frequency_hz",
    ]
    page.table(
        every.to_pandas()[columns + ["boundary_eas", "margin", "damping_g", "cleared"]],
        "envelope",
        "The first instability at each altitude (EAS and TAS in m/s, its matched Mach number), the 1.15 boundary "
        "(EAS), the margin to it, and the critical mode's damping g at V_D (nan: no instability below the search limit, "
        "1.5 times the boundary or Mach 0.9)",
        floatfmt=".5g",
    )
    for case in cases:
        margins = [row["margin"] for row in case.rows if row["margin"] is not None]
        lowest = f"; lowest margin {100 * min(margins):+.1f} %" if margins else ""
        page.text(f"**{case.name}: {'cleared' if case.cleared else 'not cleared'}**{lowest}.")
    page.text(
        f"**The envelope: {'cleared' if every.cleared else 'not cleared'}** (every case must clear it)."
    )
    figure = every.plot(title="Goland wing, doublet lattice: V-h")
    page.figure(
        figure.figure, "vh", "V–h: the envelope, its 1.15 boundary and each case's first instability (EAS)"
    )
    limit = every.limiting
    case = next(c for c in cases if c.name == limit["case"]) if limit else cases[0]
    plot = case.plot(altitude=limit["altitude"] if limit else None)
    page.figure(plot.figure, "vg", f"V-g-f of the lowest margin, {case.name} (TAS), with g = −0.03 dotted")
