"""The integrals of the weak form (docs/model.md).

Every physical coefficient multiplies an integral of basis products, weighted by the coefficient where
it varies along the span. The basis and the tests are sampled once per basis at composite Gauss points
that break at the stations of the wing's tables (`aeroflex.spanwise`), so every integral of a
polynomial property is exact on each segment; the model is assembled from them by weighting and
adding: a new gain, airspeed or coefficient costs no basis evaluation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, partial

import numpy as np

from .basis import ElementBasis, LegendreBasis, gauss_points

__all__ = ["Assembly", "Projection", "assemble", "composite_points", "weighted_gram", "EXTRA_POINTS"]

EXTRA_POINTS = 5
"""Gauss points per segment beyond the order N: N + 5 points integrate degree 2N + 9 exactly, the
products of two basis functions (degree N + 1 each) with a property of degree up to 7 on the segment:
a linear table, the products of linear tables in the mass (ρ x_c²) and in the strip loads (b⁴ a²)."""


@dataclass(frozen=True, eq=False)
class Projection:
    """Tests against the basis: v tests the bending equation, u the twist.

    The weak form tested with the basis itself (v = f_j, u = h_j) gives the Galerkin equations; tested
    with the rigid motions the clamped basis leaves out (v = 1, v = y, u = 1) it gives the root shear,
    bending moment and torque by force summation (docs/loads.md).

    Attributes
    ----------
    points, weights : ndarray, shape (P,)
        The quadrature, m and m.
    v, u : ndarray, shapes (P, n_v) and (P, n_u)
        The tests at the points.
    f, h : ndarray, shape (P, N)
        The basis at the points.
    v_at, u_at : callable
        The tests at any stations ``y`` (m): arrays (len(y), n_v) and (len(y), n_u).
    v_slope_at : callable
        The bending tests' slopes v' at any stations ``y`` (1/m times the tests' unit): (len(y), n_v).
    length : float
        Span l, m.
    """

    points: np.ndarray
    weights: np.ndarray
    v: np.ndarray
    u: np.ndarray
    f: np.ndarray
    h: np.ndarray
    v_at: Callable[[np.ndarray], np.ndarray]
    u_at: Callable[[np.ndarray], np.ndarray]
    v_slope_at: Callable[[np.ndarray], np.ndarray]
    length: float

    def gram(self, test: str, trial: str, weight=None) -> np.ndarray:
        """``∫ weight · test_i trial_k dy`` of the tests ``"v"`` or ``"u"`` against the basis ``"f"`` or
        ``"h"``, `weight` sampled at `points` (None: 1)."""
        return weighted_gram(getattr(self, test), getattr(self, trial), self.weights, weight)

    def span(self, test: str, weight=None) -> np.ndarray:
        """``∫ weight · test_i dy``: the tests against a load `weight` along the span (None: 1)."""
        w = self.weights if weight is None else self.weights * weight
        return getattr(self, test).T @ w

    @cached_property
    def vf(self) -> np.ndarray:
        """``∫ v_i f_k dy``."""
        return self.gram("v", "f")

    @cached_property
    def vh(self) -> np.ndarray:
        """``∫ v_i h_k dy``."""
        return self.gram("v", "h")

    @cached_property
    def uf(self) -> np.ndarray:
        """``∫ u_i f_k dy``."""
        return self.gram("u", "f")

    @cached_property
    def uh(self) -> np.ndarray:
        """``∫ u_i h_k dy``."""
        return self.gram("u", "h")

    @cached_property
    def v_tip(self) -> np.ndarray:
        """``v_i(l)``."""
        return self.v_at(np.array([self.length]))[0]

    @cached_property
    def u_tip(self) -> np.ndarray:
        """``u_i(l)``."""
        return self.u_at(np.array([self.length]))[0]


@dataclass(frozen=True, eq=False)
class Assembly:
    """The integrated-Legendre basis of one order on one span, sampled for the weak form's integrals.

    Attributes
    ----------
    basis : LegendreBasis or ElementBasis
        The basis these integrals belong to.
    breakpoints : ndarray
        Where the quadrature breaks: 0, the stations of the tables, l (m).
    galerkin : Projection
        The basis tested with itself.
    root : Projection
        The basis tested with the rigid motions v = 1, v = y and u = 1 (the root loads).
    curvature, slope : ndarray, shape (P, N)
        ``f_k''`` and ``h_k'`` at the quadrature points (1/m⁰ and 1).
    """

    basis: LegendreBasis | ElementBasis
    breakpoints: np.ndarray
    galerkin: Projection
    root: Projection
    curvature: np.ndarray
    slope: np.ndarray

    @property
    def order(self) -> int:
        """The order N asked for: functions per field, or per element and field."""
        return self.basis.order

    @property
    def size(self) -> int:
        """Functions per field."""
        return self.basis.size

    @property
    def points(self) -> np.ndarray:
        """The quadrature points, m."""
        return self.galerkin.points

    def stiffness(self, bending=None, twist=None) -> tuple[np.ndarray, np.ndarray]:
        """``∫ EI f_j'' f_k'' dy`` and ``∫ GJ h_j' h_k' dy`` with EI = `bending` and GJ = `twist` sampled
        at the points (None: 1; then both are diagonal for this basis)."""
        w = self.galerkin.weights
        return weighted_gram(self.curvature, self.curvature, w, bending), weighted_gram(
            self.slope, self.slope, w, twist
        )

    def matches(self, basis, breakpoints: np.ndarray) -> bool:
        """Whether this assembly samples `basis` with these quadrature `breakpoints`."""
        return self.basis == basis and np.array_equal(self.breakpoints, breakpoints)


def weighted_gram(left: np.ndarray, right: np.ndarray, weights: np.ndarray, weight=None) -> np.ndarray:
    """``Σ_p w_p weight_p left_pi right_pk``: the quadrature of the products of the columns of `left` and
    `right` sampled at the points, weighted by `weight` there (None: 1)."""
    w = weights if weight is None else weights * weight
    return (left * w[:, None]).T @ right


def rigid_bending(y) -> np.ndarray:
    """The rigid bending tests v = 1 and v = y at stations `y` (m), shape (len(y), 2)."""
    y = np.asarray(y, dtype=float)
    return np.stack([np.ones_like(y), y], axis=1)


def rigid_bending_slope(y) -> np.ndarray:
    """The slopes of the rigid bending tests, v' = 0 and v' = 1, at stations `y` (m), shape (len(y), 2)."""
    return np.stack([np.zeros(np.size(y)), np.ones(np.size(y))], axis=1)


def rigid_twist(y) -> np.ndarray:
    """The rigid twist test u = 1 at stations `y` (m), shape (len(y), 1)."""
    return np.ones((np.size(y), 1))


def composite_points(count: int, breakpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points and weights, `count` per segment between consecutive `breakpoints` (m)."""
    unit, weights = gauss_points(count, 1.0)
    widths = np.diff(breakpoints)
    points = breakpoints[:-1, None] + widths[:, None] * unit[None, :]
    return points.ravel(), (widths[:, None] * weights[None, :]).ravel()


def assemble(order: int, length: float, breakpoints=None, elements=None) -> Assembly:
    """Sample the basis for the weak form's integrals on composite Gauss–Legendre points.

    Parameters
    ----------
    order : int
        Number N of basis functions per field (per element with `elements`), N >= 1.
    length : float
        Span length l, m.
    breakpoints : array_like, optional
        Stations where a property's table has a kink or a jump (m, 0 and l included); default 0 and l.
    elements : sequence of float, optional
        The breaks 0 < … < l of an `ElementBasis`; default the global `LegendreBasis`.

    Returns
    -------
    Assembly
    """
    basis = LegendreBasis(order, length) if elements is None else ElementBasis(order, tuple(elements))
    stations = np.array([0.0, length]) if breakpoints is None else np.asarray(breakpoints, dtype=float)
    if elements is not None:
        stations = np.union1d(stations, elements)
    y, w = composite_points(order + EXTRA_POINTS, stations)
    f, h = basis.bending(y), basis.twist(y)
    return Assembly(
        basis=basis,
        breakpoints=stations,
        galerkin=Projection(
            y, w, f, h, f, h, basis.bending, basis.twist, partial(basis.bending, derivative=1), length
        ),
        root=Projection(
            y,
            w,
            rigid_bending(y),
            rigid_twist(y),
            f,
            h,
            rigid_bending,
            rigid_twist,
            rigid_bending_slope,
            length,
        ),
        curvature=basis.bending(y, 2),
        slope=basis.twist(y, 1),
    )
