"""The deflection and rate budgets of the flaps: the weights of designs on flap commands and the limits
their gust responses are checked against (docs/flaps.md, "Designs on the flaps")."""

from __future__ import annotations

import math

import pandas as pd

from .plant import as_built

__all__ = ["DEFLECTION_BUDGET", "RATE_BUDGET", "flap_budgets", "assumed_notes"]

DEFLECTION_BUDGET = math.radians(10.0)
"""rad: the deflection budget of a flap without ``max_deflection`` (an assumed value)."""

RATE_BUDGET = math.radians(60.0)
"""rad/s: the rate budget of a flap without ``max_rate`` (an assumed value)."""


def flap_budgets(flaps) -> pd.DataFrame:
    """One row per flap: ``flap``, ``deflection`` (rad) and ``rate`` (rad/s), its ``max_deflection`` and
    ``max_rate`` or `DEFLECTION_BUDGET` and `RATE_BUDGET` where it has none, and ``assumed`` (either was)."""
    rows = [
        {
            "flap": f.name,
            "deflection": DEFLECTION_BUDGET if f.max_deflection is None else f.max_deflection,
            "rate": RATE_BUDGET if f.max_rate is None else f.max_rate,
            "assumed": f.max_deflection is None or f.max_rate is None,
        }
        for f in flaps
    ]
    return pd.DataFrame(rows, columns=["flap", "deflection", "rate", "assumed"])


def assumed_notes(flaps, budgets: bool = False, parameters=None) -> list[str]:
    """What is assumed about the flaps, one sentence each: the default servo and, with `budgets`, the
    default deflection and rate budgets; given the `parameters` under the doublet lattice, what its
    panels make of each flap where that differs from the flap given."""
    notes = []
    if parameters is not None and parameters.aero.doublet_lattice:
        for given, built in zip(flaps, as_built(parameters, flaps)):
            if built != given:
                notes.append(
                    f"flap {given.name}: the lattice's panels make it y = {built.y1:g} to {built.y2:g} m at "
                    f"{built.chord_fraction:g} chord (given {given.y1:g} to {given.y2:g} m at {given.chord_fraction:g}); "
                    "the results are for the flap as the panels make it."
                )
    for f in flaps:
        bandwidth, damping, assumed = f.servo
        if assumed:
            notes.append(
                f"flap {f.name}: assumed servo, {bandwidth:.6g} rad/s ({bandwidth / (2 * math.pi):.3g} Hz), "
                f"damping {damping:g}."
            )
    if budgets:
        table = flap_budgets(flaps)
        for name in table.flap[table.assumed]:
            notes.append(
                f"flap {name}: no max_deflection or max_rate; the assumed budget "
                f"({math.degrees(DEFLECTION_BUDGET):g} deg, {math.degrees(RATE_BUDGET):g} deg/s) stands in."
            )
    return notes
