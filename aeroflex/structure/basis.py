"""Integrated-Legendre Galerkin basis on the span and its quadrature.

The bending functions satisfy ``f_k''(y) = P_k(2y/l - 1)``, ``f_k(0) = f_k'(0) = 0`` and the twist
functions ``h_k'(y) = P_k(2y/l - 1)``, ``h_k(0) = 0`` (docs/model.md), so only the essential
conditions at the root are built in and the tip conditions come out of the weak form
(docs/model.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre

from ..core.limits import check_integer

__all__ = [
    "LegendreBasis",
    "ElementBasis",
    "integrated_legendre",
    "MAX_BASIS_SIZE",
    "gauss_points",
    "DEFAULT_ORDER",
    "MAX_ORDER",
    "check_order",
]

DEFAULT_ORDER = 8
"""Basis functions per field. Measured, not assumed: the smallest N at which every closed-loop
eigenvalue of ``paper`` right of −1/(2η) agrees with order 2N to 1e-9 relative (N = 7: 1.0e-9,
N = 8: 1.5e-10); ``tests/test_model.py`` re-measures it with `spectrum.converged_order`."""

MAX_ORDER = 64
"""Largest order accepted. Up to it the converged eigenvalues stay put (N = 16, 32, 64 agree to
1e-7, a test checks it) although the raw mass matrix's condition number grows like N⁸; beyond
it round-off in the modal transformation, not the basis, sets the accuracy."""


def integrated_legendre(k: int, integrations: int) -> np.ndarray:
    """Legendre-series coefficients of the `integrations`-fold integral of P_k from ξ = −1 (its
    derivatives for negative counts)."""
    c = np.zeros(k + 1)
    c[-1] = 1.0
    if integrations > 0:
        return legendre.legint(c, m=integrations, lbnd=-1.0)
    return legendre.legder(c, m=-integrations) if integrations < 0 else c


@lru_cache(maxsize=256)
def _series(order: int, integrations: int) -> tuple[np.ndarray, ...]:
    """`integrated_legendre` of P_0 … P_(order−1) (in ξ = 2y/l − 1), kept: a sweep evaluates the same basis
    thousands of times."""
    series = tuple(integrated_legendre(k, integrations) for k in range(order))
    for c in series:
        c.flags.writeable = False
    return series


def check_order(order) -> int:
    """`order` as an int, or a `ParameterError` unless it is an integer from 1 to `MAX_ORDER`."""
    return check_integer("order", order, 1, MAX_ORDER)


def gauss_points(count: int, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points and weights on ``[0, length]``.

    Parameters
    ----------
    count : int
        Number of points; exact for polynomials of degree ``2 * count - 1``.
    length : float
        Span length l, m.

    Returns
    -------
    y, w : ndarray, shape (count,)
        Points (m) and weights (m).
    """
    xi, w = legendre.leggauss(count)
    return 0.5 * length * (xi + 1.0), 0.5 * length * w


@dataclass(frozen=True)
class LegendreBasis:
    """The integrated-Legendre functions of order ``order`` per field on a span of length ``length``.

    Parameters
    ----------
    order : int
        Number N of basis functions per field (bending and twist each).
    length : float
        Span length l, m.
    """

    order: int
    length: float

    @property
    def size(self) -> int:
        """Functions per field: the order."""
        return self.order

    def bending(self, y: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Values of ``f_k`` or their derivatives at points ``y``.

        Parameters
        ----------
        y : array_like, shape (m,)
            Span positions, m.
        derivative : {0, 1, 2, 3}
            Which derivative in y (units 1/m per derivative).

        Returns
        -------
        ndarray, shape (m, order)
        """
        if not 0 <= derivative <= 3:
            raise ValueError(f"derivative = {derivative}: the bending basis has derivatives 0 to 3")
        return self._evaluate(y, integrations=2 - derivative)

    def twist(self, y: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Values of ``h_k`` (``derivative=0``) or ``h_k'`` (``derivative=1``) at points ``y``.

        Returns
        -------
        ndarray, shape (m, order)
        """
        return self._evaluate(y, integrations=1 - derivative)

    def _evaluate(self, y: np.ndarray, integrations: int) -> np.ndarray:
        if integrations < -1:
            raise ValueError(f"derivative too high for this basis: {integrations} integrations left")
        y = np.asarray(y)
        xi = (
            2.0 * y.astype(complex if np.iscomplexobj(y) else float) / self.length - 1.0
        )  # complex: a complex step
        scale = (0.5 * self.length) ** integrations
        return np.stack([legendre.legval(xi, scale * c) for c in _series(self.order, integrations)], axis=-1)


MAX_BASIS_SIZE = 128
"""Most functions per field of an element basis (elements × order)."""


@dataclass(frozen=True)
class ElementBasis:
    """Integrated-Legendre functions on elements joined at `breaks`.

    On each element the bending curvature ``f''`` and the twist slope ``h'`` run through the Legendre
    polynomials P_0 … P_{order−1} of the element's coordinate and vanish elsewhere; f, f' and h are their
    integrals from the root. So f is C¹ and h continuous across the breaks, the root conditions hold,
    and where the wing's properties jump or kink at a break the basis keeps the exponential rate a
    global polynomial loses (docs/model.md). On one element it is `LegendreBasis`.

    Parameters
    ----------
    order : int
        Functions per element and field.
    breaks : tuple of float
        0 = y_0 < y_1 < … < y_E = l, m.
    """

    order: int
    breaks: tuple[float, ...]

    @property
    def length(self) -> float:
        """Span l, m."""
        return self.breaks[-1]

    @property
    def size(self) -> int:
        """Functions per field: order × elements, element by element."""
        return self.order * (len(self.breaks) - 1)

    def bending(self, y: np.ndarray, derivative: int = 0) -> np.ndarray:
        """``f_k`` or a derivative (0 to 3) at points ``y`` (m), shape (m, size)."""
        if not 0 <= derivative <= 3:
            raise ValueError(f"derivative = {derivative}: the bending basis has derivatives 0 to 3")
        return self._evaluate(y, 2 - derivative)

    def twist(self, y: np.ndarray, derivative: int = 0) -> np.ndarray:
        """``h_k`` or ``h_k'`` at points ``y`` (m), shape (m, size)."""
        return self._evaluate(y, 1 - derivative)

    def _evaluate(self, y, integrations: int) -> np.ndarray:
        """The `integrations`-fold integral from the root of each element's P_k (−1: its derivative)."""
        if integrations < -1:
            raise ValueError(f"derivative too high for this basis: {integrations} integrations left")
        y = np.asarray(y, dtype=float)
        columns = []
        for a, b in zip(self.breaks[:-1], self.breaks[1:]):
            half = 0.5 * (b - a)
            xi = np.clip(2.0 * (y - a) / (b - a) - 1.0, -1.0, 1.0)
            inside, beyond = (y >= a) & (y <= b), y > b
            for k in range(self.order):
                c = integrated_legendre(k, integrations)
                value = half**integrations * legendre.legval(xi, c)
                if integrations == 1:  # beyond the element the slope integral holds its end value
                    value = np.where(beyond, half * legendre.legval(1.0, c), value)
                elif integrations == 2:  # and the displacement goes on straight
                    slope = half * legendre.legval(1.0, integrated_legendre(k, 1))
                    end = half**2 * legendre.legval(1.0, c)
                    value = np.where(beyond, end + slope * (y - b), value)
                else:  # the curvature (or its derivative) lives on the element only
                    value = np.where(inside & ~((y == a) & (a > 0)), value, 0.0)
                columns.append(np.where(y < a, 0.0, value))
        return np.stack(columns, axis=-1)
