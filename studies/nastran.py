"""A NASTRAN deck through aeroflex: the Goland wing written as a stick deck (CBARs, CONM2 masses, one
CAERO1 and a SPLINE2, a PK FLUTTER card), read back and run as its SOL 145 against the native route."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.aero.dlm import DLM_REDUCED_FREQUENCIES, lattice_of, resolved_frequency
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.nastran.sol145 import sol145
from aeroflex.nastran.write import stick_deck
from aeroflex.reporting.page import Page

TITLE = "A NASTRAN deck through aeroflex"

ELEMENTS = 40
"""CBARs of the written stick."""

SPEED_RANGE = (120.0, 300.0)
"""m/s: the FLUTTER card's velocities, where the followed modes' k stays below what the lattice resolves."""


def run(page: Page) -> None:
    wing = preset("goland").replace(aerodynamics="dlm")
    page.config = dataclasses.replace(page.config, parameters=wing)
    resolved = resolved_frequency(lattice_of(wing), wing.aero.reference_semichord)
    table = DLM_REDUCED_FREQUENCIES
    ks = table[table <= resolved]
    step = 10.0 if page.config.quick else 5.0
    velocities = np.arange(SPEED_RANGE[0], SPEED_RANGE[1] + step / 2, step)
    deck = stick_deck(wing, ELEMENTS, lattice=True, velocities=velocities, reduced_frequencies=ks)
    page.text(
        f"The Goland wing under the doublet lattice written by `aeroflex.nastran.write.stick_deck` as a NASTRAN "
        f"deck: {ELEMENTS} CBARs along the elastic axis with CONM2 masses (the centre of mass ahead of it), one "
        f"CAERO1 of the lattice's {wing.aero.panels_chordwise} × {wing.aero.panels_spanwise} boxes a half "
        "(SYMXZ = 1), a SPLINE2 with its slopes and twist attached, MKAERO1 at the reduced frequencies the "
        f"lattice resolves, and a PK FLUTTER card at {velocities.size} velocities. `aeroflex nastran` reads it "
        "back and runs its SOL 145 (docs/nastran.md); the deck is attached."
    )
    page.attach(f"{page.name}_goland.bdf", deck, "The deck")
    result = sol145(page.folder / f"{page.name}_goland.bdf")
    _modes(page, wing, result)
    _flutter(page, wing, result)


def _modes(page: Page, wing, result) -> None:
    deck = np.abs(result.model.structure.modes[0][:6])
    beam = Model.build(wing.replace(basis="elements"), 16)
    rows = [
        {"mode": label, "deck (rad/s)": d, "Galerkin beam (rad/s)": b, "relative difference": d / b - 1}
        for label, d, b in zip(beam.mode_labels[:6], deck, beam.frequencies[:6])
    ]
    page.table(
        pd.DataFrame(rows),
        "modes",
        f"The deck's normal modes (ARPACK on its {ELEMENTS} CBARs) against the Galerkin beam's (elements, N = 16): "
        "the lumped masses' h² error",
        floatfmt=".5g",
    )


def _flutter(page: Page, wing, result) -> None:
    crossing = result.crossings()[0]
    native = flutter_analysis(Model.build(wing, page.config.order), SPEED_RANGE, method="pk")
    state_space = flutter_analysis(result.model, SPEED_RANGE)
    rows = [
        {
            "route": "deck, SOL 145 PK (g = 0 between its velocities)",
            "flutter speed (m/s)": crossing["velocity"],
            "frequency (Hz)": crossing["frequency_hz"],
        },
        {
            "route": "native, p-k on the Galerkin beam",
            "flutter speed (m/s)": native.speed,
            "frequency (Hz)": native.frequency / (2 * np.pi),
        },
        {
            "route": "deck, state space on the rational fit",
            "flutter speed (m/s)": state_space.speed,
            "frequency (Hz)": np.nan
            if state_space.frequency is None
            else state_space.frequency / (2 * np.pi),
        },
    ]
    page.table(
        pd.DataFrame(rows),
        "flutter",
        "Flutter by the deck route and the native route, the same lattice",
        floatfmt=".6g",
    )
    page.figure(
        result.plot(title="The deck's SOL 145: V-g and V-f by mode").figure,
        "vgf",
        "NASTRAN's flutter summary of the deck, drawn: damping g and frequency against velocity, the crossing",
    )
    page.table(
        pd.DataFrame(result.crossings()),
        "crossings",
        "The g = 0 crossings of the flutter summary, as `aeroflex nastran` prints them",
        floatfmt=".5g",
    )
