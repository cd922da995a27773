"""Time responses of the reduced model by the exact matrix exponential."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .model import Model
from .parameters import Controller, ParameterError

__all__ = ["response", "static_state", "sup_norms", "tip_effort"]


def response(
    model: Model,
    x0: np.ndarray,
    times: np.ndarray,
    *,
    speed_ratio: float = 1.0,
    closed_loop: bool = True,
    controller: Controller | None = None,
) -> np.ndarray:
    """States at uniformly spaced `times` (s) from `x0` at t = times[0], unforced.

    The step map e^{AΔt} is computed once, so every sample is exact up to round-off.

    Returns
    -------
    ndarray, shape (len(times), 2n)
    """
    times = np.asarray(times, dtype=float)
    steps = np.diff(times)
    if times.ndim != 1 or times.size < 1 or (steps.size and not np.allclose(steps, steps[0], rtol=1e-9)):
        raise ParameterError("times: need a 1-D, uniformly spaced array")
    c = controller or model.parameters.controller
    a = model.state_matrix(speed_ratio, k1=c.k1, k2=c.k2, eps1=c.eps1, eps2=c.eps2, closed_loop=closed_loop)
    step = scipy.linalg.expm(a * steps[0]) if steps.size else np.eye(a.shape[0])
    out = np.empty((times.size, a.shape[0]))
    out[0] = x0
    for k in range(1, times.size):
        out[k] = step @ out[k - 1]
    return out


def static_state(
    model: Model, tip_force: float, tip_moment: float, *, speed_ratio: float = 0.0
) -> np.ndarray:
    """State at rest under a static tip force (N) and moment (N·m), without controller.

    This is the deflection the model takes under those loads, so released at t = 0 it lies in the
    domain of the operator; with ``speed_ratio = 0`` it is the in-vacuo static deflection.
    """
    n = model.size
    a = model.state_matrix(speed_ratio, closed_loop=False)
    stiffness = -a[n:, :n]  # v̇ = −K̃ w + b u at rest
    w = np.linalg.solve(stiffness, model.input_map @ np.array([tip_force, tip_moment]))
    return np.concatenate([w, np.zeros(n)])


def sup_norms(model: Model, states: np.ndarray, points: int = 201) -> dict[str, np.ndarray]:
    """``‖ω‖∞`` (m), ``‖ω_y‖∞`` (rad) and ``‖φ‖∞`` (rad) over the span for each state."""
    y = np.linspace(0.0, model.parameters.wing.l, points)
    omega, phi = model.fields(states, y)
    omega_y, _ = model.fields(states, y, 1)
    return {
        "omega": np.abs(omega).max(axis=-1),
        "omega_y": np.abs(omega_y).max(axis=-1),
        "phi": np.abs(phi).max(axis=-1),
    }


def tip_effort(model: Model, states: np.ndarray, controller: Controller | None = None) -> np.ndarray:
    """The paper's control law along states: ``[L_tip, M_tip] = −K y``, shape (2, len(states)), N and N·m."""
    return -(model.feedback_gain(controller) @ model.output_matrix @ np.asarray(states).T)
