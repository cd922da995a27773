"""A finite-element peer of aeroflex's basis, built with scikit-fem on the same weak form.

Cubic Hermite elements (C¹) for bending, quadratic Lagrange elements for twist; the store and the
tip inputs enter at y = l as in docs/model.md; the root conditions remove the DOFs at y = 0.
Used only by the benchmarks (scikit-fem is the ``bench`` extra, not a runtime dependency).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from skfem import Basis, BilinearForm, ElementLineHermite, ElementLineP2, MeshLine
from skfem.helpers import dd, grad

from aeroflex.parameters import Parameters
from aeroflex.spanwise import along_span


def _field(*factors):
    """y ↦ the product of properties (numbers or `Section` tables) at y."""
    return lambda y: np.prod([along_span(f, y) for f in factors], axis=0)


@BilinearForm
def _mass(u, v, w):
    return w["weight"] * u * v


@BilinearForm
def _bending_stiffness(u, v, w):
    return w["weight"] * dd(u)[0, 0] * dd(v)[0, 0]


@BilinearForm
def _twist_stiffness(u, v, w):
    return w["weight"] * grad(u)[0] * grad(v)[0]


def _assemble(form, basis: Basis, field, other: Basis | None = None) -> np.ndarray:
    """The form weighted by `field` (y ↦ values) at the quadrature points."""
    weight = field(basis.global_coordinates()[0])
    return (
        form.assemble(basis, weight=weight) if other is None else form.assemble(basis, other, weight=weight)
    ).toarray()


def _free(basis: Basis) -> np.ndarray:
    return basis.complement_dofs(basis.get_dofs(lambda x: np.isclose(x[0], 0.0)))


def refine(a: np.ndarray, values: np.ndarray, steps: int = 2) -> np.ndarray:
    """Eigenvalues refined by inverse iteration and the two-sided Rayleigh quotient.

    The stiff Kelvin–Voigt modes give the first-order matrix a norm far above the slow eigenvalues,
    which limits a dense solver's absolute accuracy to about eps·‖A‖. The residual of a slow
    eigenvector is computed accurately entry by entry, so a few Rayleigh-quotient steps recover
    the slow eigenvalues to about eps relative to themselves.
    """
    n = a.shape[0]
    out = np.array(values, dtype=complex)
    rng = np.random.default_rng(0)
    for k, lam in enumerate(out):
        x = rng.standard_normal(n) + 0j
        y = x.copy()
        for _ in range(steps):
            shifted = a - lam * np.eye(n)
            x = np.linalg.solve(shifted, x)
            y = np.linalg.solve(shifted.conj().T, y)
            x, y = x / np.linalg.norm(x), y / np.linalg.norm(y)
            lam = (y.conj() @ a @ x) / (y.conj() @ x)
        out[k] = lam
    return out


def closed_loop_matrix(p: Parameters, elements: int, speed_ratio: float = 1.0) -> np.ndarray:
    """Closed-loop first-order matrix (energy coordinates) of the FEM model with `elements` elements of
    equal length, plus nodes at the stations of the tables and at the masses; the tip store and the
    masses along the span are point inertias (docs/model.md)."""
    w, a, c = p.wing, p.aero, p.controller
    nodes = np.union1d(np.linspace(0.0, w.l, elements + 1), [*p.stations, *(m.y for m in w.masses)])
    mesh = MeshLine(nodes)
    bw, bp = Basis(mesh, ElementLineHermite(), intorder=8), Basis(mesh, ElementLineP2(), intorder=8)
    fw, fp = _free(bw), _free(bp)
    tip = np.array([[w.l]])
    tw = bw.probes(tip).toarray()[0][fw]
    tp = bp.probes(tip).toarray()[0][fp]

    def gram(field, test: Basis, trial: Basis | None = None) -> np.ndarray:
        """∫ field · test · trial on the free DOFs (rows: test, columns: trial)."""
        rows, cols = (fw if test is bw else fp), (fw if (trial or test) is bw else fp)
        if trial is None:
            return _assemble(_mass, test, field)[np.ix_(rows, cols)]
        return _assemble(_mass, trial, field, test)[np.ix_(rows, cols)]

    kw = _assemble(_bending_stiffness, bw, _field(w.EI))[np.ix_(fw, fw)]
    kp = _assemble(_twist_stiffness, bp, _field(w.GJ))[np.ix_(fp, fp)]

    def inertia(y):  # about the elastic axis, I_w + ρ x_c²
        return along_span(w.I_w, y) + along_span(w.rho, y) * along_span(w.x_c, y) ** 2

    mass = np.block(
        [
            [gram(_field(w.rho), bw), gram(_field(w.rho, w.x_c), bw, bp)],
            [gram(_field(w.rho, w.x_c), bp, bw), gram(inertia, bp)],
        ]
    )
    points = [*w.store, *w.masses]
    for m in points:  # point inertias: the tip store and the masses along the span
        at = np.array([[m.y]])
        pw, pp = bw.probes(at).toarray()[0][fw], bp.probes(at).toarray()[0][fp]
        mass += np.block(
            [
                [m.mass * np.outer(pw, pw), m.mass * m.offset * np.outer(pw, pp)],
                [m.mass * m.offset * np.outer(pp, pw), m.inertia_about_axis * np.outer(pp, pp)],
            ]
        )
    nw, npf = fw.size, fp.size
    zero = np.zeros((nw, npf))
    s = speed_ratio
    stiffness = np.block(
        [[kw, -(s**2) * gram(_field(a.alpha_w), bw, bp)], [zero.T, kp - s**2 * gram(_field(a.alpha_phi), bp)]]
    )
    kw_damped = _assemble(_bending_stiffness, bw, _field(w.eta_w, w.EI))[np.ix_(fw, fw)]
    kp_damped = _assemble(_twist_stiffness, bp, _field(w.eta_phi, w.GJ))[np.ix_(fp, fp)]
    damping = np.block(
        [
            [kw_damped - s * gram(_field(a.gamma_w), bw), -s * gram(_field(a.beta_w), bw, bp)],
            [-s * gram(_field(a.gamma_phi), bp, bw), kp_damped - s * gram(_field(a.beta_phi), bp)],
        ]
    )
    tips = np.zeros((nw + npf, 2))
    tips[:nw, 0], tips[nw:, 1] = tw, tp
    stiffness = stiffness + tips @ np.diag([c.k1 * c.eps1, c.k2 * c.eps2]) @ tips.T
    damping = damping + tips @ np.diag([c.k1, c.k2]) @ tips.T
    # Same conditioning as aeroflex: the in-vacuo modes of (K_s, M) by a symmetric generalized
    # eigensolve, then energy coordinates, so the stiff Kelvin–Voigt rows do not swamp the slow modes.
    structural = scipy.linalg.block_diag(kw, kp)
    omega2, modes = scipy.linalg.eigh(structural, mass)
    omega = np.sqrt(omega2)
    n = omega.size
    lower = np.hstack([-(modes.T @ stiffness @ modes) / omega[None, :], -(modes.T @ damping @ modes)])
    return np.vstack([np.hstack([np.zeros((n, n)), np.diag(omega)]), lower])
