"""Adaptive Gauss–Kronrod quadrature of vector-valued integrands on [0, ∞), batched: every round
evaluates the integrand once, at the nodes of all the intervals still being refined.

Used where an answer is an integral over frequency that must be right to its stated accuracy on
sharp resonances (the turbulence statistics, docs/loads.md).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .errors import NumericalError

__all__ = ["integrate_half_line", "gauss_kronrod"]

# The 15-point Kronrod extension of the 7-point Gauss–Legendre rule on [-1, 1]: nodes (the Gauss
# nodes are the odd entries, counted from 1) and weights of both rules.
_KRONROD_NODES = np.array(
    [
        0.991455371120812639206854697526329,
        0.949107912342758524526189684047851,
        0.864864423359769072789712788640926,
        0.741531185599394439863864773280788,
        0.586087235467691130294144845693013,
        0.405845151377397166906606412076961,
        0.207784955007898467600689403773245,
        0.0,
    ]
)
_KRONROD_WEIGHTS = np.array(
    [
        0.022935322010529224963732008058970,
        0.063092092629978553290700663189204,
        0.104790010322250183839876322541518,
        0.140653259715525918745189590510238,
        0.169004726639267902826583426598550,
        0.190350578064785409913256402421014,
        0.204432940075298892414161999234649,
        0.209482141084727828012999174891714,
    ]
)
_GAUSS_WEIGHTS = np.array(
    [
        0.129484966168869693270611432679082,
        0.279705391489276667901467771423780,
        0.381830050505118944950369775488975,
        0.417959183673469387755102040816327,
    ]
)
_NODES = np.concatenate([-_KRONROD_NODES[:-1], _KRONROD_NODES[::-1]])
_WEIGHTS_K = np.concatenate([_KRONROD_WEIGHTS[:-1], _KRONROD_WEIGHTS[::-1]])
_WEIGHTS_G = np.zeros(15)
_WEIGHTS_G[[1, 3, 5, 13, 11, 9]] = np.concatenate([_GAUSS_WEIGHTS[:-1], _GAUSS_WEIGHTS[:-1]])
_WEIGHTS_G[7] = _GAUSS_WEIGHTS[-1]


def gauss_kronrod() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes on [-1, 1] and the Kronrod (15-point) and Gauss (7-point, zero elsewhere) weights."""
    return _NODES.copy(), _WEIGHTS_K.copy(), _WEIGHTS_G.copy()


def integrate_half_line(
    integrand: Callable[[np.ndarray], np.ndarray],
    breakpoints,
    *,
    rtol: float = 1e-6,
    max_rounds: int = 60,
    max_intervals: int = 20_000,
) -> np.ndarray:
    """``∫₀^∞ f(x) dx`` of each column of a vector-valued integrand, to `rtol` relative per column.

    Parameters
    ----------
    integrand : callable
        ``f(x)`` for an ascending array of x > 0 (shape (P,)), returning shape (P, k). (Ascending,
        because python-control's frequency responses sort their frequencies.)
    breakpoints : array_like
        Positive points where f changes fast (resonances); the last one starts the tail, which is
        integrated in ``t = b/x`` on (0, 1].
    rtol : float
        Relative accuracy per column (the Kronrod–Gauss difference, summed over the intervals).

    Returns
    -------
    ndarray, shape (k,)
        Columns whose integral does not converge (an integrand decaying as 1/x or slower) are inf.

    Raises
    ------
    NumericalError
        When `max_rounds` bisection rounds or `max_intervals` intervals do not reach `rtol` on a
        column that converges.
    """
    points = np.unique(np.asarray(breakpoints, dtype=float))
    points = points[points > 0]
    last = points[-1]
    divergent = _slow_tail(integrand, last)
    edges = np.concatenate([[0.0], points])
    lower = np.concatenate([edges[:-1], [0.0]])
    upper = np.concatenate([edges[1:], [1.0]])
    tail = np.zeros(lower.size, dtype=bool)
    tail[-1] = True
    value, error = _rule(integrand, lower, upper, tail, last, divergent)
    for _ in range(max_rounds):
        total = value.sum(axis=0)
        allowed = rtol * np.abs(total) + 1e-300
        short = error.sum(axis=0) > allowed
        if not short.any():
            return np.where(divergent, np.inf, total)
        # bisect every interval above its share of a column still short, and at least the worst one
        refine = np.any(error[:, short] > allowed[short] / lower.size, axis=1)
        refine[np.argmax(error[:, short] / allowed[short], axis=0)] = True
        if lower.size + refine.sum() > max_intervals:
            break
        middle = 0.5 * (lower[refine] + upper[refine])
        new_lower = np.concatenate([lower[refine], middle])
        new_upper = np.concatenate([middle, upper[refine]])
        new_tail = np.concatenate([tail[refine], tail[refine]])
        new_value, new_error = _rule(integrand, new_lower, new_upper, new_tail, last, divergent)
        keep = ~refine
        lower, upper, tail = (
            np.concatenate([a[keep], b])
            for a, b in ((lower, new_lower), (upper, new_upper), (tail, new_tail))
        )
        value, error = np.vstack([value[keep], new_value]), np.vstack([error[keep], new_error])
    raise NumericalError(
        f"the frequency integral did not reach {rtol:g} relative within {max_intervals} intervals "
        f"and {max_rounds} bisection rounds"
    )


def _rule(integrand, lower, upper, tail, last, divergent) -> tuple[np.ndarray, np.ndarray]:
    """Kronrod values and |Kronrod − Gauss| errors of each interval, shape (intervals, k); zero in
    the `divergent` columns."""
    half = 0.5 * (upper - lower)
    t = (0.5 * (upper + lower))[:, None] + half[:, None] * _NODES[None, :]
    x = np.where(tail[:, None], last / np.where(tail[:, None], t, 1.0), t)
    jacobian = np.where(tail[:, None], last / np.where(tail[:, None], t, 1.0) ** 2, 1.0) * half[:, None]
    points, where = np.unique(x.ravel(), return_inverse=True)
    f = integrand(points)[where].reshape(*x.shape, -1) * jacobian[..., None]
    kronrod = np.einsum("ipk,p->ik", f, _WEIGHTS_K)
    gauss = np.einsum("ipk,p->ik", f, _WEIGHTS_G)
    kronrod[:, divergent] = gauss[:, divergent] = 0.0
    return kronrod, np.abs(kronrod - gauss)


def _slow_tail(integrand, start: float) -> np.ndarray:
    """Columns whose integrand decays no faster than x^(−1.05) far beyond `start` (not integrable)."""
    x = start * np.array([1e3, 1e4])
    f = np.abs(integrand(x))
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.log(f[1] / f[0]) / np.log(10.0)
    return (f[1] > 1e-300) & ~(slope < -1.05)
