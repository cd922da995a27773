"""The parameter-free matrices of the weak form (docs/model.md).

Every physical coefficient multiplies one of a few integrals of basis products, so the integrals are
computed once per basis and the model is assembled from them by scaling and adding: a new gain,
airspeed or coefficient costs no quadrature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .basis import LegendreBasis, gauss_points

__all__ = ["Assembly", "Projection", "assemble"]


@dataclass(frozen=True, eq=False)
class Projection:
    """Integrals of test functions against the basis: v tests the bending equation, u the twist.

    The weak form tested with the basis itself (v = f_j, u = h_j) gives the Galerkin equations; tested
    with the rigid motions the clamped basis leaves out (v = 1, v = y, u = 1) it gives the root shear,
    bending moment and torque by force summation (docs/loads.md).

    Attributes
    ----------
    vf, vh : ndarray, shape (n_v, N)
        ``∫ v_i f_k dy`` and ``∫ v_i h_k dy``.
    uf, uh : ndarray, shape (n_u, N)
        ``∫ u_i f_k dy`` and ``∫ u_i h_k dy``.
    v_tip, u_tip : ndarray, shape (n_v,) and (n_u,)
        The tests at the tip, ``v_i(l)`` and ``u_i(l)``.
    v_span, u_span : ndarray, shape (n_v,) and (n_u,)
        ``∫ v_i dy`` and ``∫ u_i dy``: the tests against a load uniform along the span.
    """

    vf: np.ndarray
    vh: np.ndarray
    uf: np.ndarray
    uh: np.ndarray
    v_tip: np.ndarray
    u_tip: np.ndarray
    v_span: np.ndarray
    u_span: np.ndarray


@dataclass(frozen=True, eq=False)
class Assembly:
    """Integrals of the integrated-Legendre basis of one order on one span.

    Attributes
    ----------
    basis : LegendreBasis
        The basis these integrals belong to.
    galerkin : Projection
        The basis tested with itself: ``∫ f_j f_k dy``, ``∫ f_j h_k dy``, ``∫ h_j h_k dy`` (m⁵, m⁴, m³).
    root : Projection
        The basis tested with the rigid motions v = 1, v = y and u = 1 (the root loads).
    stiff_f, stiff_h : ndarray, shape (N, N)
        ``∫ f_j'' f_k'' dy`` and ``∫ h_j' h_k' dy`` (m); diagonal for this basis.
    tip_f, tip_h : ndarray, shape (N,)
        ``f_k(l)`` (m²) and ``h_k(l)`` (m): the tip input and output maps.
    """

    basis: LegendreBasis
    galerkin: Projection
    root: Projection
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


def _projection(v, u, v_tip, u_tip, f, h, w) -> Projection:
    """The `Projection` of tests sampled as columns of `v` and `u` at quadrature points with weights `w`."""
    return Projection(
        vf=_gram(v, f, w),
        vh=_gram(v, h, w),
        uf=_gram(u, f, w),
        uh=_gram(u, h, w),
        v_tip=v_tip,
        u_tip=u_tip,
        v_span=v.T @ w,
        u_span=u.T @ w,
    )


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
    f_tip, h_tip = basis.bending(tip)[0], basis.twist(tip)[0]
    # the rigid tests have degree <= 1, so their products with the basis are integrated exactly too
    v_rigid, u_rigid = np.stack([np.ones_like(y), y], axis=1), np.ones((y.size, 1))
    return Assembly(
        basis=basis,
        galerkin=_projection(f, h, f_tip, h_tip, f, h, w),
        root=_projection(v_rigid, u_rigid, np.array([1.0, length]), np.ones(1), f, h, w),
        stiff_f=_gram(basis.bending(y, 2), basis.bending(y, 2), w),
        stiff_h=_gram(basis.twist(y, 1), basis.twist(y, 1), w),
        tip_f=f_tip,
        tip_h=h_tip,
    )
