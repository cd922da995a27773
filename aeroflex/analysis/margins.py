"""Gain, phase and disk margins of the two tip loops against airspeed, from the frequency response.

python-control's ``stability_margins`` on a `StateSpace` goes through polynomials, which break on
the Galerkin model as its order grows (at N = 8 per field it raises ``LinAlgError``). Here the loop
frequency response is computed from the state space by batched linear solves on a dense logarithmic
grid, the crossovers are bracketed on that grid and refined by root finding on the exact response,
and the result is python-control's margins tuple ``(gm, pm, sm, wpc, wgc, wms)``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from functools import partial

import control
import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize_scalar

from ..core.limits import MAX_SWEEP_POINTS, check_points
from ..core.parallel import ExecutorSpec, map_points
from ..model import Model
from ..parameters import Controller
from .locus import loop
from .spectrum import damping_ratio

__all__ = [
    "state_space_response",
    "response_function",
    "loop_margins",
    "disk_margin",
    "margins_table",
    "frequency_grid",
    "MARGIN_COLUMNS",
]

MARGIN_COLUMNS = [
    "airspeed",
    "speed_ratio",
    "spectral_abscissa",
    "min_damping_ratio",
    "L_gain_margin",
    "L_phase_margin_deg",
    "L_wcg",
    "L_wcp",
    "M_gain_margin",
    "M_phase_margin_deg",
    "M_wcg",
    "M_wcp",
    "disk_margin",
    "stable",
]
"""Columns of `margins_table`: ``*_wcg`` is the gain-crossover frequency (where the phase margin is
read), ``*_wcp`` the phase-crossover frequency (where the gain margin is read), rad/s."""


RESPONSE_BLOCK_BYTES = 1 << 27
"""Most memory (bytes) of the stack of shifted state matrices one batched solve of a frequency response
takes: 128 MB (the tapered wing's 3 000 frequencies of 192 states took 3.6 GB in one stack)."""


MODAL_RESPONSE_RTOL = 1e-9
"""Largest relative difference, at the checked frequencies, between the modal form of a frequency
response and direct solves that `response_function` accepts; beyond it (eigenvectors too ill-conditioned)
it solves at every frequency."""

CHECKED_FREQUENCIES = 9
"""Frequencies, log-spaced across the grid, at which `response_function` checks its modal form."""


def response_function(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, span: tuple[float, float]
) -> Callable[[np.ndarray], np.ndarray]:
    """``ω ↦ C (jωI − A)⁻¹ B`` (rad/s) for frequencies in `span`, decomposed once: in the eigenvector
    basis of A, ``(C V) diag(1/(jω − λ)) (V⁻¹ B)``, O(n) per frequency, where that form meets direct
    solves at each of `CHECKED_FREQUENCIES` across `span` to `MODAL_RESPONSE_RTOL` of its own size;
    else (eigenvectors too ill-conditioned) by batched direct solves (`state_space_response`).

    Returns
    -------
    callable
        Frequencies ω (any shape) to a complex array of shape ``ω.shape + (p, m)``.
    """
    direct = partial(state_space_response, a, b, c)
    values, vectors = np.linalg.eig(a)
    try:
        left, right = c @ vectors, np.linalg.solve(vectors, b.astype(complex))
    except np.linalg.LinAlgError:  # defective: no eigenvector basis
        return direct

    def modal(omega) -> np.ndarray:
        omega = np.asarray(omega, dtype=float)
        poles = 1.0 / (1j * omega.ravel()[:, None] - values[None, :])
        out = np.einsum("pn,fn,nm->fpm", left, poles, right)
        return out.reshape(omega.shape + out.shape[1:])

    check = np.geomspace(*span, CHECKED_FREQUENCIES)
    expected, found = direct(check), modal(check)
    size = np.abs(expected).max(axis=(1, 2), keepdims=True)
    if np.all(np.abs(found - expected) <= MODAL_RESPONSE_RTOL * np.maximum(size, 1e-300)):
        return modal
    return direct


def state_space_response(a: np.ndarray, b: np.ndarray, c: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """``C (jωI − A)⁻¹ B`` at each frequency, by batched linear solves.

    Returns
    -------
    ndarray of complex, shape ``omega.shape + (p, m)``
    """
    omega = np.asarray(omega, dtype=float)
    n = a.shape[0]
    flat = omega.ravel()
    block = max(1, RESPONSE_BLOCK_BYTES // (16 * n * n))  # the stack of shifted matrices stays bounded
    out = np.empty(flat.shape + (c.shape[0], b.shape[1]), dtype=complex)
    for start in range(0, flat.size, block):
        w = flat[start : start + block]
        shifted = 1j * w[:, None, None] * np.eye(n) - a
        out[start : start + block] = c @ np.linalg.solve(
            shifted, np.broadcast_to(b, w.shape + b.shape).astype(complex)
        )
    return out.reshape(omega.shape + out.shape[1:])


def frequency_grid(a: np.ndarray, points: int = 3000) -> np.ndarray:
    """Log grid from 1/100 of the smallest to 100 times the largest modal frequency below 1e4 rad/s."""
    freq = np.abs(np.linalg.eigvals(a))
    freq = freq[(freq > 0) & (freq < 1e4)]
    lo, hi = (freq.min() / 100, freq.max() * 100) if freq.size else (1e-2, 1e4)
    return np.geomspace(lo, hi, points)


def _crossings(values: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)


def loop_margins(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, omega: np.ndarray | None = None
) -> tuple[float, float, float, float, float, float]:
    """Stability margins of the SISO loop ``L(s) = c (sI − A)⁻¹ b`` under negative feedback.

    Same definitions and choices as `control.stability_margins`: gain margin ``1/|L|`` at the phase
    crossover whose margin is closest to 1 on a log scale, phase margin of smallest magnitude, and
    the smallest local minimum of the distance of the Nyquist curve to −1 inside the grid.

    Returns
    -------
    gm, pm, sm, wpc, wgc, wms : float
        Gain margin (factor, ``inf`` if no phase crossover), phase margin (deg, ``inf`` if no gain
        crossover), stability margin, phase-crossover, gain-crossover and stability-margin
        frequencies (rad/s, NaN where undefined).
    """
    omega = frequency_grid(a) if omega is None else np.asarray(omega, dtype=float)

    transfer = response_function(a, b, c, (float(omega.min()), float(omega.max())))

    def response(w):
        return transfer(np.asarray(w, dtype=float))[..., 0, 0]

    grid = response(omega)
    # phase crossovers: Im L = 0 with Re L < 0; gain crossovers: |L| = 1
    w180 = np.array(
        [
            brentq(lambda w: response(w).imag, omega[i], omega[i + 1], xtol=1e-14, rtol=1e-13)
            for i in _crossings(grid.imag)
        ]
    )
    w180 = w180[response(w180).real < 0] if w180.size else w180
    wc = np.array(
        [
            brentq(lambda w: abs(response(w)) - 1, omega[i], omega[i + 1], xtol=1e-14, rtol=1e-13)
            for i in _crossings(np.abs(grid) - 1)
        ]
    )
    # stability margin: interior local minima of |1 + L|, refined
    distance = np.abs(grid + 1)
    minima = np.flatnonzero((distance[1:-1] < distance[:-2]) & (distance[1:-1] <= distance[2:])) + 1
    refined = [
        minimize_scalar(
            lambda w: abs(response(w) + 1),
            bounds=(omega[i - 1], omega[i + 1]),
            method="bounded",
            options={"xatol": 1e-12 * omega[i + 1]},
        )
        for i in minima
    ]
    sm, wms = min(((float(r.fun), float(r.x)) for r in refined), default=(np.inf, np.nan))
    with np.errstate(divide="ignore"):
        gms = 1.0 / np.abs(response(w180)) if w180.size else np.array([])
    if gms.size and not np.isinf(gms).all():
        k = int(np.argmin(np.abs(np.log(gms))))
        gm, wpc = float(gms[k]), float(w180[k])
    else:
        gm, wpc = np.inf, np.nan
    if wc.size:
        pms = np.remainder(np.angle(response(wc), deg=True), 360.0) - 180.0
        k = int(np.argmin(np.abs(pms)))
        pm, wgc = float(pms[k]), float(wc[k])
    else:
        pm, wgc = np.inf, np.nan
    return gm, pm, sm, wpc, wgc, wms


DISK_MARGIN_TOL = 1e-6
"""Relative accuracy in frequency to which `disk_margin` refines its worst frequency."""


def disk_margin(loop_ss: control.StateSpace, omega: np.ndarray, *, minima: int = 3) -> tuple[float, float]:
    """Balanced disk margin of a MIMO loop (broken where `loop_ss` is cut, negative feedback) and its
    frequency: the smallest of slycot's μ-bound disk margins over the grid `omega` (rad/s), refined
    around the `minima` lowest local minima of the grid by a bounded scalar search to `DISK_MARGIN_TOL`
    relative in frequency.

    Returns
    -------
    margin : float
        The balanced disk margin α (dimensionless).
    frequency : float
        Where it is reached, rad/s.
    """

    def margins(w) -> np.ndarray:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return np.asarray(control.disk_margins(loop_ss, np.atleast_1d(w), returnall=True)[0], dtype=float)

    omega = np.asarray(omega, dtype=float)
    grid = margins(omega)
    padded = np.concatenate([[np.inf], grid, [np.inf]])
    local = np.flatnonzero((padded[1:-1] <= padded[:-2]) & (padded[1:-1] <= padded[2:]))
    best = (float(grid.min()), float(omega[np.argmin(grid)]))
    for i in local[np.argsort(grid[local])][:minima]:
        lo, hi = omega[max(i - 1, 0)], omega[min(i + 1, omega.size - 1)]
        found = minimize_scalar(
            lambda w: float(margins(w)[0]),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": DISK_MARGIN_TOL * lo},
        )
        best = min(best, (float(found.fun), float(found.x)))
    return best


def _disk_margin(model: Model, airspeed: float, controller: Controller, omega: np.ndarray) -> float:
    """Balanced disk margin of the two-loop system broken at the plant input (needs slycot)."""
    a = model.state_matrix(airspeed, closed_loop=False)
    gain = model.feedback_gain(controller)
    loop_ss = control.ss(a, model.state_input_matrix, gain @ model.output_matrix, np.zeros((2, 2)))
    return disk_margin(loop_ss, omega)[0]


def _margin_row(model: Model, ctrl: Controller, disk: bool, airspeed: float) -> dict:
    """One row of `margins_table` at an airspeed, m/s."""
    closed = np.linalg.eigvals(model.state_matrix(airspeed, controller=ctrl))
    row = dict(
        airspeed=airspeed,
        speed_ratio=float(model.speed_ratio(airspeed)),
        spectral_abscissa=float(closed.real.max()),
        min_damping_ratio=float(np.nanmin(damping_ratio(closed))),
    )
    omega = None
    for name, vary in (("L", "k1"), ("M", "k2")):
        a, b, c, design = loop(model, vary, airspeed=airspeed, controller=ctrl)
        omega = frequency_grid(a) if omega is None else omega
        gm, pm, _, wpc, wgc, _ = loop_margins(a, b, design * c, omega)
        row |= {
            f"{name}_gain_margin": gm,
            f"{name}_phase_margin_deg": pm,
            f"{name}_wcg": wgc,
            f"{name}_wcp": wpc,
        }
    row["stable"] = bool(row["spectral_abscissa"] < 0)
    # a disk margin measures how far a stable loop is from instability: undefined for an unstable one
    row["disk_margin"] = _disk_margin(model, airspeed, ctrl, omega[::6]) if disk and row["stable"] else np.nan
    return row


def margins_table(
    model: Model,
    airspeeds,
    *,
    controller: Controller | None = None,
    disk: bool = True,
    progress: bool = False,
    executor: ExecutorSpec = None,
) -> pd.DataFrame:
    """Margins of each tip loop (the other closed) and the disk margin, against airspeed.

    Parameters
    ----------
    model : Model
    airspeeds : array_like
        Airspeeds U at which to evaluate, m/s.
    controller : Controller, optional
        Default the parameter set's.
    disk : bool
        Compute the MIMO disk margin (slycot's mu bound; the slowest column).
    progress : bool
        Show a progress bar.
    executor : Executor or str, optional
        Run the airspeeds there (one task each); the table is the same as the serial one.

    Returns
    -------
    DataFrame
        Columns `MARGIN_COLUMNS`. Infinite margins stay ``inf``, undefined ones ``NaN`` (the disk
        margin where the closed loop is not asymptotically stable).
    """
    ctrl = controller or model.controller
    speeds = np.atleast_1d(np.asarray(airspeeds, dtype=float)).ravel()
    model.speed_ratio(speeds)  # admissible airspeeds, checked before the work
    check_points("airspeeds", speeds.size, MAX_SWEEP_POINTS)
    rows = map_points(
        partial(_margin_row, model, ctrl, disk),
        [float(u) for u in speeds],
        executor=executor,
        progress=progress,
        desc="margins",
    )
    return pd.DataFrame(rows, columns=MARGIN_COLUMNS)
