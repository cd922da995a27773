"""A deck's grid points and coordinate systems: where each GRID is in the basic system, and the axes of
its displacement system there (docs/nastran.md, "Grids and coordinate systems").

A coordinate system has an origin and three unit axes in the basic system. CORD2R, CORD2C and CORD2S
define them by three points in a reference system (A the origin, B on the z axis, C in the xz plane);
CORD1R, CORD1C and CORD1S by three grid points. A rectangular system's coordinates are (x, y, z), a
cylindrical one's (R, θ, z) and a spherical one's (R, θ, φ), angles in degrees. A grid's position is
given in its CP system and its displacements in its CD system, whose axes in a cylindrical or spherical
system are the local ones at the grid (radial, tangential, axial or meridional).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from .bulk import Card, Deck

__all__ = ["CoordinateSystem", "Geometry", "geometry_of", "BASIC"]

KINDS = {"R": "rectangular", "C": "cylindrical", "S": "spherical"}


@dataclass(frozen=True)
class CoordinateSystem:
    """A coordinate system: `origin` (3,) and `axes` (3, 3; columns the unit x, y, z axes) in the basic
    system, and its `kind` (``R``, ``C`` or ``S``)."""

    cid: int
    kind: str
    origin: np.ndarray
    axes: np.ndarray

    def to_basic(self, coordinates) -> np.ndarray:
        """Basic positions of points given by their coordinates in this system (n, 3): x, y, z, or R, θ, z,
        or R, θ, φ (degrees)."""
        return self.origin + self._local(np.asarray(coordinates, dtype=float)) @ self.axes.T

    def frames(self, coordinates) -> np.ndarray:
        """The axes of this system at points given by their coordinates (n, 3, 3; columns the axes in the
        basic system): its own axes if rectangular, the local radial, tangential and axial (or
        meridional) ones otherwise."""
        c = np.asarray(coordinates, dtype=float).reshape(-1, 3)
        if self.kind == "R":
            return np.broadcast_to(self.axes, (len(c), 3, 3)).copy()
        theta = np.radians(c[:, 1])
        if self.kind == "C":
            local = np.stack(
                [
                    np.stack([np.cos(theta), np.sin(theta), 0 * theta], axis=-1),
                    np.stack([-np.sin(theta), np.cos(theta), 0 * theta], axis=-1),
                    np.broadcast_to([0.0, 0.0, 1.0], (len(c), 3)),
                ],
                axis=-1,
            )
        else:
            phi = np.radians(c[:, 2])
            st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
            local = np.stack(
                [
                    np.stack([st * cp, st * sp, ct], axis=-1),
                    np.stack([ct * cp, ct * sp, -st], axis=-1),
                    np.stack([-sp, cp, 0 * phi], axis=-1),
                ],
                axis=-1,
            )
        return self.axes @ local

    def _local(self, c: np.ndarray) -> np.ndarray:
        """Rectangular coordinates along this system's axes."""
        if self.kind == "R":
            return c
        r, theta = c[..., 0], np.radians(c[..., 1])
        if self.kind == "C":
            return np.stack([r * np.cos(theta), r * np.sin(theta), c[..., 2]], axis=-1)
        phi = np.radians(c[..., 2])
        return np.stack(
            [r * np.sin(theta) * np.cos(phi), r * np.sin(theta) * np.sin(phi), r * np.cos(theta)], axis=-1
        )


BASIC = CoordinateSystem(0, "R", np.zeros(3), np.eye(3))
"""The basic system (CID 0)."""


@dataclass(frozen=True)
class Geometry:
    """The grid points of a deck in the basic system.

    Attributes
    ----------
    ids : ndarray of int, shape (g,)
        GRID ids, ascending.
    positions : ndarray, shape (g, 3)
        Their positions in the basic system, the deck's length unit.
    frames : ndarray, shape (g, 3, 3)
        The axes of each grid's displacement (CD) system there, as columns in the basic system.
    systems : dict
        The coordinate systems by CID (0: basic).
    """

    ids: np.ndarray
    positions: np.ndarray
    frames: np.ndarray
    systems: dict

    def index(self, grid: int, card: Card | None = None, field: int | None = None) -> int:
        """The row of GRID `grid`; one line naming `card` and its `field` if there is no such grid."""
        row = int(np.searchsorted(self.ids, grid))
        if row < self.ids.size and self.ids[row] == grid:
            return row
        where = "" if card is None else f"{card.where(field)}: "
        raise ParameterError(f"{where}GRID {grid} is not in the deck")


def geometry_of(deck: Deck) -> Geometry:
    """The deck's coordinate systems and grid points (`Geometry`). A reference to a system or grid the
    deck does not define, a system defined in terms of itself, degenerate defining points and a
    repeated id are each one line naming the card."""
    grids = deck.by_id("GRID")
    definitions = _system_cards(deck)
    systems: dict[int, CoordinateSystem] = {0: BASIC}
    positions: dict[int, np.ndarray] = {}

    def position(grid: int, card: Card, field: int) -> np.ndarray:
        if grid not in grids:
            raise ParameterError(f"{card.where(field)}: GRID {grid} is not in the deck")
        if grid not in positions:
            g = grids[grid]
            cp = g.integer(1, 0)
            positions[grid] = system(cp, g, 1).to_basic([g.real(i, 0.0) for i in (2, 3, 4)])
        return positions[grid]

    defining: set[int] = set()  # systems being defined: met again, one is defined through itself

    def system(cid: int, card: Card, field: int) -> CoordinateSystem:
        if cid in systems:
            return systems[cid]
        if cid not in definitions:
            raise ParameterError(f"{card.where(field)}: coordinate system {cid} is not in the deck")
        if cid in defining:
            raise ParameterError(
                f"{definitions[cid].where()}: coordinate system {cid} is defined through itself"
            )
        defining.add(cid)
        definition = definitions[cid]
        systems[cid] = _define(definition, cid, position, lambda c, f: system(c, definition, f))
        defining.discard(cid)
        return systems[cid]

    ids = np.array(sorted(grids), dtype=int)
    out_positions = np.array([position(int(i), grids[int(i)], 0) for i in ids]).reshape(-1, 3)
    frames = np.array(
        [_displacement_frame(grids[int(i)], system, out_positions[k]) for k, i in enumerate(ids)]
    )
    for cid, card in definitions.items():
        system(cid, card, 0)
    return Geometry(ids, out_positions, frames.reshape(-1, 3, 3), dict(systems))


def _system_cards(deck: Deck) -> dict[int, Card]:
    """Each coordinate system's card by CID; a CORD2 card may define two systems, a CORD1 card two."""
    out: dict[int, Card] = {}
    for card in deck.named(*(f"CORD{n}{k}" for n in (1, 2) for k in KINDS)):
        starts = (0,) if card.name.startswith("CORD2") else (0, 4)
        for start in starts:
            if start and not card.given(start):
                continue
            cid = card.integer(start)
            if cid == 0 or cid in out:
                raise ParameterError(
                    f"{card.where(start)}: coordinate system {cid} is defined twice (or is 0)"
                )
            out[cid] = card if not start else Card(card.name, card.fields[start:], card.source, card.line)
    return out


def _define(card: Card, cid: int, position, system) -> CoordinateSystem:
    """The system of a CORD1 (three grids) or CORD2 (three points in a reference system) card."""
    kind = card.name[-1]
    if card.name.startswith("CORD2"):
        reference = system(card.integer(1, 0), 1)
        a, b, c = (
            reference.to_basic([card.real(i, 0.0) for i in range(start, start + 3)]) for start in (2, 5, 8)
        )
    else:
        a, b, c = (position(card.integer(i), card, i) for i in (1, 2, 3))
    z = b - a
    x_ish = c - a
    y = np.cross(z, x_ish)
    scale = max(np.linalg.norm(z) * np.linalg.norm(x_ish), 1e-300)
    if np.linalg.norm(z) == 0 or np.linalg.norm(y) <= 1e-12 * scale:
        raise ParameterError(
            f"{card.where()}: coordinate system {cid}: its points A, B and C lie on one line"
        )
    z, y = z / np.linalg.norm(z), y / np.linalg.norm(y)
    return CoordinateSystem(cid, kind, a, np.stack([np.cross(y, z), y, z], axis=1))


def _displacement_frame(grid: Card, system, position: np.ndarray) -> np.ndarray:
    """The axes of a grid's CD system at the grid (3, 3)."""
    cd = grid.integer(5, 0)
    frame_system = system(cd, grid, 5)
    if frame_system.kind == "R":
        return frame_system.axes
    local = _coordinates_in(frame_system, position)
    return frame_system.frames(local)[0]


def _coordinates_in(system: CoordinateSystem, position: np.ndarray) -> np.ndarray:
    """A basic position's coordinates in a cylindrical or spherical system (R, θ, z or R, θ, φ; degrees)."""
    x, y, z = system.axes.T @ (position - system.origin)
    if system.kind == "C":
        return np.array([math.hypot(x, y), math.degrees(math.atan2(y, x)), z])
    r = math.sqrt(x * x + y * y + z * z)
    return np.array([r, math.degrees(math.acos(z / r)) if r else 0.0, math.degrees(math.atan2(y, x))])
