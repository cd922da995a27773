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


@BilinearForm
def _mass(u, v, w):
    return u * v


@BilinearForm
def _bending_stiffness(u, v, w):
    return dd(u)[0, 0] * dd(v)[0, 0]


@BilinearForm
def _twist_stiffness(u, v, w):
    return grad(u)[0] * grad(v)[0]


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
    """Closed-loop first-order matrix (energy coordinates) of the FEM model with `elements` elements."""
    w, a, c = p.wing, p.aero, p.controller
    mesh = MeshLine(np.linspace(0.0, w.l, elements + 1))
    bw, bp = Basis(mesh, ElementLineHermite(), intorder=8), Basis(mesh, ElementLineP2(), intorder=8)
    fw, fp = _free(bw), _free(bp)
    tip = np.array([[w.l]])
    tw = bw.probes(tip).toarray()[0][fw]
    tp = bp.probes(tip).toarray()[0][fp]
    gram_ff = _mass.assemble(bw).toarray()[np.ix_(fw, fw)]
    gram_hh = _mass.assemble(bp).toarray()[np.ix_(fp, fp)]
    gram_fh = _mass.assemble(bp, bw).toarray()[np.ix_(fw, fp)]  # rows: bending test, cols: twist trial
    kw = _bending_stiffness.assemble(bw).toarray()[np.ix_(fw, fw)]
    kp = _twist_stiffness.assemble(bp).toarray()[np.ix_(fp, fp)]
    nw, npf = fw.size, fp.size
    zero = np.zeros((nw, npf))
    mass = np.block(
        [
            [
                w.rho * gram_ff + w.m_s * np.outer(tw, tw),
                w.x_c * (w.rho * gram_fh + w.m_s * np.outer(tw, tp)),
            ],
            [
                w.x_c * (w.rho * gram_fh.T + w.m_s * np.outer(tp, tw)),
                w.I_w_star * gram_hh + w.J_s_star * np.outer(tp, tp),
            ],
        ]
    )
    s = speed_ratio
    stiffness = np.block(
        [[w.EI * kw, -(s**2) * a.alpha_w * gram_fh], [zero.T, w.GJ * kp - s**2 * a.alpha_phi * gram_hh]]
    )
    damping = np.block(
        [
            [w.eta_w * w.EI * kw - s * a.gamma_w * gram_ff, -s * a.beta_w * gram_fh],
            [-s * a.gamma_phi * gram_fh.T, w.eta_phi * w.GJ * kp - s * a.beta_phi * gram_hh],
        ]
    )
    tips = np.zeros((nw + npf, 2))
    tips[:nw, 0], tips[nw:, 1] = tw, tp
    stiffness = stiffness + tips @ np.diag([c.k1 * c.eps1, c.k2 * c.eps2]) @ tips.T
    damping = damping + tips @ np.diag([c.k1, c.k2]) @ tips.T
    # Same conditioning as aeroflex: the in-vacuo modes of (K_s, M) by a symmetric generalized
    # eigensolve, then energy coordinates, so the stiff Kelvin–Voigt rows do not swamp the slow modes.
    structural = scipy.linalg.block_diag(w.EI * kw, w.GJ * kp)
    omega2, modes = scipy.linalg.eigh(structural, mass)
    omega = np.sqrt(omega2)
    n = omega.size
    lower = np.hstack([-(modes.T @ stiffness @ modes) / omega[None, :], -(modes.T @ damping @ modes)])
    return np.vstack([np.hstack([np.zeros((n, n)), np.diag(omega)]), lower])
