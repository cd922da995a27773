"""A deck as an aeroflex modal model: its normal modes, and the doublet lattice of its boxes moved by its
splines, tabulated over reduced frequency (docs/nastran.md, "A deck as a modal model").

The model is an `aeroflex.modal.ModalModel` in the deck's own units, so every analysis that takes one
(p-k, k, the state space on the rational fit, spectra, loci, margins) runs on it.
"""

from __future__ import annotations

import numpy as np

from ..aero.dlm import PanelGrid, pressure_matrices
from ..aero.tabulated import TabulatedForces
from ..core.errors import ParameterError
from ..modal import ModalModel
from ..structure.modal import ModalStructure
from .aerodynamics import boxes_of
from .bulk import Deck
from .geometry import geometry_of
from .splines import modal_forces, splines_of
from .structure import DOF_PER_GRID, normal_modes, structure_of

__all__ = ["deck_model"]


def deck_model(
    deck: Deck,
    *,
    modes: int,
    reduced_frequencies,
    mach: float = 0.0,
    air_density: float | None = None,
    units: str | None = None,
    progress: bool = False,
) -> ModalModel:
    """The deck's `modes` lowest normal modes with the generalized forces of its CAERO1 boxes through its
    SPLINE2 cards at `reduced_frequencies` (k = ω (REFC/2) / V) and Mach `mach`, in the air of
    `air_density` (default the AERO card's RHOREF), the deck's units (`units="SI"` where they are)."""
    geometry = geometry_of(deck)
    fe = structure_of(deck, geometry)
    frequencies, shapes = normal_modes(fe, modes)
    boxes = boxes_of(deck, geometry)
    splined = splines_of(deck, geometry, boxes)
    ks = np.atleast_1d(np.asarray(reduced_frequencies, dtype=float))
    if not (ks.size and np.all(np.isfinite(ks)) and ks[0] >= 0 and np.all(np.diff(ks) > 0)):
        raise ParameterError(f"reduced_frequencies = {ks.tolist()}: must increase from k >= 0")
    lattice = PanelGrid(None, 0, 0, boxes.mirrored, boxes.aerogrid)
    b = 0.5 * boxes.reference_chord
    pressures = pressure_matrices(lattice, ks, mach=mach, semichord=b, progress=progress)
    forces = modal_forces(pressures, splined, boxes, shapes, ks)
    density = _rhoref(deck) if air_density is None else air_density
    g = geometry.ids.size
    frames = geometry.frames
    cd = shapes.T.reshape(modes, g, 2, 3)
    basic = np.einsum("gij,mgkj->mgki", frames, cd).reshape(modes, g, DOF_PER_GRID)
    structure = ModalStructure.from_arrays(
        {
            "mass": np.eye(modes),
            "stiffness": np.diag(frequencies**2),
            "grids": geometry.positions,
            "shapes": basic,
        },
        where=f"deck {deck.files[0]!r}",
    )
    table = TabulatedForces.from_arrays({"k": ks, "Q": forces}, modes, where=f"deck {deck.files[0]!r}")
    return ModalModel(structure, table, b, density, title=f"NASTRAN deck {deck.files[0]}", units=units)


def _rhoref(deck: Deck) -> float:
    (card,) = deck.named("AERO") or [None]
    if card is None or not card.given(3):
        raise ParameterError("the deck's air density: give air_density, or RHOREF on its AERO card")
    return card.real(3)
