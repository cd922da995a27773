"""The parameter-free matrices of the weak form (docs/model.md).

Every physical coefficient multiplies one of a few integrals of basis products, so the integrals are
computed once per basis and the model is assembled from them by scaling and adding: a new gain,
airspeed or coefficient costs no quadrature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .basis import LegendreBasis, gauss_points

__all__ = ["Assembly", "assemble"]


@dataclass(frozen=True, eq=False)
class Assembly:
    """Integrals of the integrated-Legendre basis of one order on one span.

    Attributes
    ----------
    basis : LegendreBasis
        The basis these integrals belong to.
    gram_ff, gram_fh, gram_hh : ndarray, shape (N, N)
        ``∫ f_j f_k dy``, ``∫ f_j h_k dy``, ``∫ h_j h_k dy`` (m⁵, m⁴, m³).
    stiff_f, stiff_h : ndarray, shape (N, N)
        ``∫ f_j'' f_k'' dy`` and ``∫ h_j' h_k' dy`` (m); diagonal for this basis.
    tip_f, tip_h : ndarray, shape (N,)
        ``f_k(l)`` (m²) and ``h_k(l)`` (m): the tip input and output maps.
    """

    basis: LegendreBasis
    gram_ff: np.ndarray
    gram_fh: np.ndarray
    gram_hh: np.ndarray
    stiff_f: np.ndarray
    stiff_h: np.ndarray
    tip_f: np.ndarray
    tip_h: np.ndarray

    @property
    def order(self) -> int:
        """Number N of basis functions per field."""
        return self.basis.order


def _gram(left: np.ndarray, right: np.ndarray, weights: np.ndarray) -> np.ndarray:
    return (left * weights[:, None]).T @ right


def assemble(order: int, length: float) -> Assembly:
    """Integrate the basis products of the weak form exactly by Gauss–Legendre quadrature.

    Parameters
    ----------
    order : int
        Number N of basis functions per field, N >= 1.
    length : float
        Span length l, m.

    Returns
    -------
    Assembly
    """
    basis = LegendreBasis(order, length)
    # f_k has degree k + 2, so products have degree <= 2N + 2: N + 2 points are exact.
    y, w = gauss_points(order + 2, length)
    f, h = basis.bending(y), basis.twist(y)
    tip = np.array([length])
    return Assembly(
        basis=basis,
        gram_ff=_gram(f, f, w),
        gram_fh=_gram(f, h, w),
        gram_hh=_gram(h, h, w),
        stiff_f=_gram(basis.bending(y, 2), basis.bending(y, 2), w),
        stiff_h=_gram(basis.twist(y, 1), basis.twist(y, 1), w),
        tip_f=basis.bending(tip)[0],
        tip_h=basis.twist(tip)[0],
    )
