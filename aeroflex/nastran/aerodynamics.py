"""A deck's lifting surfaces: its CAERO1 panels divided into boxes as NASTRAN numbers them, in
panelaero's grid form, with the reference chord and symmetry of its AERO or AEROS card (docs/nastran.md,
"Lifting surfaces").

A CAERO1 is a trapezoid: its leading-edge points P1 (inboard) and P4 (outboard) in its CP system, its
edge chords X12 and X43 along the aerodynamic x axis (the flow's). It is divided into NSPAN × NCHORD
equal boxes, or at the fractions of the AEFACT lists LSPAN and LCHORD. Box ``EID + i`` is the i-th,
chordwise first. Each box carries its doublet at the quarter chord, its downwash point at three
quarters, its area and its normal; a deck with ``SYMXZ = 1`` (a half model of a symmetric wing) is
mirrored in its xz plane, so that the lattice sees both halves, as `aeroflex.aero.dlm` does for its own
wings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from .bulk import Card, Deck
from .geometry import Geometry

__all__ = ["Boxes", "boxes_of", "reference_density", "MAX_BOXES"]

MAX_BOXES = 4000
"""Most boxes of one deck, both halves counted (its pressure matrices are dense: boxes² a frequency)."""


@dataclass(frozen=True, eq=False)
class Boxes:
    """The boxes of a deck's lifting surfaces.

    Attributes
    ----------
    ids : ndarray of int, shape (n,)
        NASTRAN's box ids (EID of the CAERO1 and upward), of the deck's own boxes.
    corners : ndarray, shape (n, 4, 3)
        Inboard leading, inboard trailing, outboard trailing and outboard leading corners, basic system.
    aerogrid : dict
        panelaero's grid of the deck's boxes, then (with `mirrored`) their mirror images in y, in the same
        order: ``n``, ``offset_j``, ``offset_l``, ``offset_k``, ``offset_P1``, ``offset_P3``, ``N``,
        ``A``, ``l``.
    mirrored : bool
        The deck says ``SYMXZ = 1``: its boxes are half of a symmetric wing.
    reference_chord : float
        REFC (AERO) or CREF (AEROS), the deck's length unit: k = ω (REFC / 2) / V.
    """

    ids: np.ndarray
    corners: np.ndarray
    aerogrid: dict
    mirrored: bool
    reference_chord: float

    @property
    def size(self) -> int:
        """The deck's own boxes."""
        return self.ids.size


def boxes_of(deck: Deck, geometry: Geometry) -> Boxes:
    """The boxes of the deck's CAERO1 cards (`Boxes`), with its AERO or AEROS card's reference chord and
    symmetry. A missing AEFACT, PAERO1 or system, a degenerate panel, bodies on a PAERO1, ground effect
    (``SYMXY``) and antisymmetry (``SYMXZ = -1``) are each one line naming the card."""
    reference, mirrored, flow = _reference(deck, geometry)
    factors, properties = deck.by_id("AEFACT"), deck.by_id("PAERO1")
    ids, corners = [], []
    for card in deck.named("CAERO1"):
        box_ids, box_corners = _caero1(card, geometry, factors, properties, flow)
        ids.append(box_ids)
        corners.append(box_corners)
    if not ids:
        raise ParameterError("the deck has no CAERO1: no lifting surface to put the aerodynamics on")
    ids, corners = np.concatenate(ids), np.concatenate(corners)
    count = ids.size * (2 if mirrored else 1)
    if count > MAX_BOXES:
        raise ParameterError(
            f"the deck's CAERO1 cards make {count} boxes, more than the {MAX_BOXES} one lattice takes"
        )
    repeated = np.unique(ids)[np.unique(ids, return_counts=True)[1] > 1]
    if repeated.size:
        raise ParameterError(f"box {repeated[0]}: two CAERO1 cards number a box alike (their EIDs overlap)")
    every = np.concatenate([corners, _mirror(corners)]) if mirrored else corners
    return Boxes(ids, corners, _aerogrid(every), mirrored, reference)


def reference_density(deck: Deck) -> float | None:
    """RHOREF of the deck's AERO card, in its units; None where it gives none (or the deck has AEROS)."""
    cards = deck.named("AERO")
    return cards[0].real(3) if cards and cards[0].given(3) else None


def _reference(deck: Deck, geometry: Geometry) -> tuple[float, bool, np.ndarray]:
    """REFC, whether the wing is mirrored, and the flow's direction (the aerodynamic x axis) in basic."""
    cards = deck.named("AERO", "AEROS")
    if len(cards) != 1:
        raise ParameterError(f"the deck has {len(cards)} AERO and AEROS cards: a flutter deck has one")
    card = cards[0]
    acsid = card.integer(0, 0)
    if acsid not in geometry.systems:
        raise ParameterError(f"{card.where(0)}: coordinate system {acsid} is not in the deck")
    flow = geometry.systems[acsid].axes[:, 0]
    refc, symxz, symxy = (2, 4, 5) if card.name == "AERO" else (2, 5, 6)
    chord = card.real(refc)
    if not chord > 0:
        raise ParameterError(f"{card.where(refc)} = {chord:g}: the reference chord must be > 0")
    xz, xy = card.integer(symxz, 0), card.integer(symxy, 0)
    if xy != 0:
        raise ParameterError(f"{card.where(symxy)} = {xy}: ground effect (SYMXY) is not read yet")
    if xz not in (0, 1):
        raise ParameterError(
            f"{card.where(symxz)} = {xz}: only symmetric (1) or no (0) xz symmetry is read yet"
        )
    return chord, xz == 1, flow


def _divisions(card: Card, count_field: int, list_field: int, factors: dict[int, Card]) -> np.ndarray:
    """Fractions 0..1 of a CAERO1's span or chord: N equal boxes, or an AEFACT list."""
    if card.given(list_field):
        sid = card.integer(list_field)
        if sid not in factors:
            raise ParameterError(f"{card.where(list_field)}: AEFACT {sid} is not in the deck")
        values = np.array(
            [factors[sid].real(i) for i in range(1, len(factors[sid])) if factors[sid].given(i)]
        )
        if not (values.size >= 2 and values[0] == 0 and values[-1] == 1 and np.all(np.diff(values) > 0)):
            raise ParameterError(f"{factors[sid].where()}: divisions must increase from 0.0 to 1.0")
        return values
    count = card.integer(count_field)
    if count < 1:
        raise ParameterError(f"{card.where(count_field)} = {count}: must be at least 1 box")
    return np.linspace(0.0, 1.0, count + 1)


def _caero1(card: Card, geometry: Geometry, factors, properties, flow) -> tuple[np.ndarray, np.ndarray]:
    """The ids and corners of one CAERO1's boxes, chordwise first."""
    pid = card.integer(1)
    if pid not in properties:
        raise ParameterError(f"{card.where(1)}: PAERO1 {pid} is not in the deck")
    if any(properties[pid].given(i) for i in range(1, len(properties[pid]))):
        raise ParameterError(f"{properties[pid].where(1)}: bodies on a PAERO1 are not read yet")
    cp = card.integer(2, 0)
    if cp not in geometry.systems:
        raise ParameterError(f"{card.where(2)}: coordinate system {cp} is not in the deck")
    system = geometry.systems[cp]
    span = _divisions(card, 3, 5, factors)
    chord = _divisions(card, 4, 6, factors)
    p1 = system.to_basic([card.real(i, 0.0) for i in (8, 9, 10)])
    p4 = system.to_basic([card.real(i, 0.0) for i in (12, 13, 14)])
    x12, x43 = card.real(11, 0.0), card.real(15, 0.0)
    if not (x12 >= 0 and x43 >= 0 and x12 + x43 > 0) or np.linalg.norm(p4 - p1) == 0:
        raise ParameterError(f"{card.where()}: a degenerate panel (its chords X12, X43 or its edge P1-P4)")

    def point(s: np.ndarray, c: np.ndarray) -> np.ndarray:
        s, c = s[:, None, None], c[None, :, None]
        return (1 - s) * (p1 + c * x12 * flow) + s * (p4 + c * x43 * flow)

    grid = point(span, chord)  # (spans + 1, chords + 1, 3)
    corners = np.stack([grid[:-1, :-1], grid[:-1, 1:], grid[1:, 1:], grid[1:, :-1]], axis=2).reshape(-1, 4, 3)
    return card.integer(0) + np.arange(corners.shape[0]), corners


def _mirror(corners: np.ndarray) -> np.ndarray:
    """The boxes' images in the xz plane, their corners reordered so that each still runs left to right."""
    image = corners * np.array([1.0, -1.0, 1.0])
    return image[:, [3, 2, 1, 0]]


def _aerogrid(corners: np.ndarray) -> dict:
    """panelaero's grid of boxes given by their corners (inboard leading, inboard trailing, outboard
    trailing, outboard leading; left to right)."""
    a, b, c, d = (corners[:, i] for i in range(4))
    lead, trail = 0.5 * (a + d), 0.5 * (b + c)
    normal = np.cross(trail - lead, d - a + c - b)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    p1, p3 = a + 0.25 * (b - a), d + 0.25 * (c - d)
    return {
        "n": corners.shape[0],
        "offset_P1": p1,
        "offset_P3": p3,
        "offset_l": 0.5 * (p1 + p3),
        "offset_j": lead + 0.75 * (trail - lead),
        "offset_k": lead + 0.5 * (trail - lead),
        "N": normal,
        "A": 0.5 * np.linalg.norm(np.cross(c - a, d - b), axis=1),
        "l": np.linalg.norm(trail - lead, axis=1),
    }
