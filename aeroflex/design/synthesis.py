"""Controller synthesis on a modal reduction, and its spillover on full-order models (docs/synthesis.md).

A design sees the r lowest in-vacuo modes (`Model.build(..., modes=r)`) at one airspeed. Every
design is a `control.StateSpace` from the four tip measurements (`aeroflex.model.OUTPUTS`) to the tip
loads ``L_tip, M_tip`` in the convention of the paper's law, ``u = −C(s) y``, so it closes on any
aeroflex plant with ``control.feedback(plant, controller)``:

* ``pd``: the paper's law, the static gain `Model.feedback_gain`;
* ``lqr``: the LQR state feedback of ``J = ∫ E/E₀ + (L_tip/L₀)² + (M_tip/M₀)² dt`` on the reduced state,
  read from the measurements by least squares (exact for r ≤ 2, where the four measurements determine
  the 2r modal states), a static gain;
* ``lqg``: the same regulator behind a Kalman filter of the tip measurements (process noise at the tip
  actuators, sensor noise per measurement), a dynamic controller of the reduced order;
* ``hinf``: the central H∞ controller (slycot) at `HINF_MARGIN` times the optimum γ of a scaled
  problem from the gust and sensor noise to the root bending moment, the wing's energy and the effort.

Every design is verified before it is returned (Riccati residuals, the closed-loop H∞ norm, and the
same design on a plant perturbed by `PERTURBATION`), or refused in one line.

The spillover of a design is its closed loop on full models that it did not see: the default order
with all modes, twice that order, and Theodorsen's loads where the parameter set has them.
"""

from __future__ import annotations

import io
import json
import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import pandas as pd

from ..analysis.simulate import static_state
from ..core.choices import SYNTHESIS_METHODS as METHODS
from ..core.errors import NumericalError, one_line
from ..loads.plant import closed_loop_blocks, gust_plant
from ..model import INPUTS, OUTPUTS, AffineFamily, Model
from ..parameters import ParameterError

__all__ = [
    "METHODS",
    "Weights",
    "Design",
    "design",
    "closed_loop_matrix",
    "closed_loop_family",
    "CONTROLLER_SUFFIXES",
    "check_controller_file",
]


@dataclass(frozen=True)
class Weights:
    """Scales of the designs (SI).

    Parameters
    ----------
    force, moment : float
        L₀ (N) and M₀ (N·m): the effort that costs as much as the energy E₀ of the wing's static
        deflection under them in still air; also the process-noise RMS of the Kalman filter and the
        effort scale of H∞.
    sensor_noise : float
        Sensor noise intensity of each measurement relative to the tip response to (L₀, M₀)
        (displacements) and that times the first in-vacuo frequency (rates).
    """

    force: float = 1.0e3
    moment: float = 5.0e2
    sensor_noise: float = 1.0e-2

    def __post_init__(self) -> None:
        for name in ("force", "moment", "sensor_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 1e-9 <= value <= 1e12):
                raise ParameterError(f"{name} = {value!r}: must be a finite number from 1e-9 to 1e12")

    def describe(self) -> str:
        """The weights as the command line names them."""
        return f"--effort-force {self.force:g} N, --effort-moment {self.moment:g} N·m, --sensor-noise {self.sensor_noise:g}"


@dataclass(frozen=True, eq=False)
class Design:
    """A controller designed on a reduced model.

    Attributes
    ----------
    method : str
    modes : int
        r, the in-vacuo modes the design saw.
    airspeed : float
        Design airspeed, m/s.
    controller : control.StateSpace
        ``u = −C(s) y``: inputs the tip measurements, outputs ``L_tip, M_tip``.
    reduced : Model
        The model the design saw.
    gamma, gamma_optimal : float or None
        H∞ only: the closed-loop H∞ norm of the scaled design problem, computed from the loop (at
        most the design level `HINF_MARGIN` γ_opt), and the optimum γ_opt; None for other methods.
    """

    method: str
    modes: int
    airspeed: float
    controller: control.StateSpace
    reduced: Model
    gamma: float | None = None
    gamma_optimal: float | None = None

    @property
    def order(self) -> int:
        """States of the controller."""
        return self.controller.nstates

    def to_dict(self) -> dict:
        """``method, modes, airspeed, order, gamma, gamma_optimal, inputs, outputs`` and the matrices
        ``A, B, C, D``."""
        c = self.controller
        return {
            "method": self.method,
            "modes": self.modes,
            "airspeed": self.airspeed,
            "order": self.order,
            "gamma": self.gamma,
            "gamma_optimal": self.gamma_optimal,
            "inputs": list(OUTPUTS),
            "outputs": list(INPUTS),
            "A": c.A.tolist(),
            "B": c.B.tolist(),
            "C": c.C.tolist(),
            "D": c.D.tolist(),
        }

    def to_pandas(self) -> pd.DataFrame:
        """One row: ``method, modes, airspeed, order, gamma, gamma_optimal`` (the matrices are in `to_dict`)."""
        keys = ("method", "modes", "airspeed", "order", "gamma", "gamma_optimal")
        data = self.to_dict()
        return pd.DataFrame([{k: data[k] for k in keys}])

    def npz(self) -> bytes:
        """The controller as a NumPy ``.npz`` archive (``A, B, C, D``, names and design data)."""
        buffer = io.BytesIO()
        data = self.to_dict()
        np.savez(buffer, **{k: np.asarray(np.nan if v is None else v) for k, v in data.items()})
        return buffer.getvalue()

    def toml(self) -> str:
        """The controller as TOML: a ``[controller]`` table with the design data and the matrices."""
        lines = [
            "# aeroflex controller: u = -C(s) y (inputs: tip measurements; outputs: L_tip, M_tip)",
            "[controller]",
        ]
        for key, value in self.to_dict().items():
            if value is not None:  # TOML has no null: an absent key is one
                lines.append(f"{key} = {_toml_value(value)}")
        return "\n".join(lines) + "\n"

    def file_content(self, out: str) -> bytes | str:
        """The controller as the file `out` names by its suffix: ``.npz`` (`npz`) or ``.toml`` (`toml`)."""
        return self.npz() if check_controller_file(out) == ".npz" else self.toml()

    def reduced_abscissa(self) -> float:
        """Spectral abscissa of the closed loop on the reduced model at the design airspeed, 1/s."""
        return float(
            np.linalg.eigvals(closed_loop_matrix(self.reduced, self.controller, self.airspeed)).real.max()
        )


CONTROLLER_SUFFIXES = (".toml", ".npz")
"""The files a controller is written to (`Design.file_content`)."""


def check_controller_file(out: str) -> str:
    """The suffix of a controller file, or a `ParameterError` naming `out` unless it is one of
    `CONTROLLER_SUFFIXES`."""
    suffix = next((s for s in CONTROLLER_SUFFIXES if str(out).endswith(s)), None)
    if suffix is None:
        raise ParameterError(f"out = {str(out)!r}: must name a {' or '.join(CONTROLLER_SUFFIXES)} file")
    return suffix


def _toml_value(value) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value)) if isinstance(value, float) else repr(value)


def _controller(a, b, c, d, name: str) -> control.StateSpace:
    return control.ss(a, b, c, d, inputs=list(OUTPUTS), outputs=list(INPUTS), name=name)


def _static(gain: np.ndarray, name: str) -> control.StateSpace:
    return _controller(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), gain, name)


def _scales(model: Model, weights: Weights) -> tuple[float, np.ndarray]:
    """E₀ (J), and the tip response ``y₀`` (m, rad, m/s, rad/s) to (L₀, M₀) in still air."""
    at_rest = static_state(model, weights.force, weights.moment, airspeed=0.0)
    energy = float(model.energy(at_rest))
    displacement = np.abs(model.output_matrix[:2] @ at_rest)
    y0 = np.concatenate([displacement, model.frequencies[0] * displacement])
    return max(energy, 1e-300), np.maximum(y0, 1e-300)


def _regulator(model: Model, airspeed: float, weights: Weights) -> np.ndarray:
    """The LQR gain K (2 × state) of the open loop at the airspeed."""
    a = model.state_matrix(airspeed, closed_loop=False)
    b = model.state_input_matrix
    energy, _ = _scales(model, weights)
    q = np.zeros(a.shape)
    structural = np.arange(2 * model.size)
    q[structural, structural] = 1.0 / (2.0 * energy)
    r = np.diag([weights.force**-2, weights.moment**-2])
    return _riccati_gain(a, b, q, r, "LQR", airspeed)


RICCATI_RESIDUAL = 1e-8
"""Largest relative residual of a Riccati solution a design accepts (docs/synthesis.md)."""


def _riccati_gain(a, b, q, r, what: str, airspeed: float) -> np.ndarray:
    """``control.lqr``'s gain, its Riccati solution checked by its residual and the closed loop by
    its eigenvalues; a one-line `NumericalError` where there is no stabilizing solution."""

    def refuse(reason: str):
        return NumericalError(
            f"{what} design at {airspeed:g} m/s: no stabilizing Riccati solution ({reason}); modes the "
            "actuators cannot reach are not damped (e.g. the lag states at zero airspeed)"
        )

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gain, x, _ = control.lqr(a, b, q, r)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        raise refuse(one_line(exc)) from None
    gain, x = np.asarray(gain), np.asarray(x)
    terms = (a.T @ x, x @ a, x @ b @ np.linalg.solve(r, b.T @ x), q)
    residual = terms[0] + terms[1] - terms[2] + terms[3]
    scale = sum(np.linalg.norm(t) for t in terms)
    if not np.isfinite(residual).all() or np.linalg.norm(residual) > RICCATI_RESIDUAL * max(scale, 1e-300):
        raise refuse(f"relative residual {np.linalg.norm(residual) / max(scale, 1e-300):.1e}")
    if np.linalg.eigvals(a - b @ gain).real.max() >= 0:
        raise refuse("the closed loop of its gain is not stable")
    return gain


def _estimator(model: Model, airspeed: float, weights: Weights) -> np.ndarray:
    """The Kalman gain L (state × 4) from the tip measurements: the regulator of the dual system, with
    process noise of intensity diag(L₀², M₀²) at the tip actuators."""
    a = model.state_matrix(airspeed, closed_loop=False)
    b, c = model.state_input_matrix, model.output_matrix
    _, y0 = _scales(model, weights)
    process = b @ np.diag([weights.force**2, weights.moment**2]) @ b.T
    sensor = np.diag((weights.sensor_noise * y0) ** 2)
    return _riccati_gain(a.T, c.T, 0.5 * (process + process.T), sensor, "Kalman filter", airspeed).T


HINF_MARGIN = 1.1
"""The H∞ design level γ as a multiple of the optimum γ_opt: the central controller at γ_opt is
singular (its Riccati solutions blow up), and its neighbourhood is where designs change with the
ninth digit of the plant; 10 % above it they are smooth (docs/synthesis.md)."""

HINF_ENERGY_WEIGHT = 0.3
"""Weight of the wing's energy among the H∞ performance outputs (``0.3² E/E₀``): without it the
problem sees the wing only through the root bending moment, its X Riccati equation is singular
(reciprocal condition 1e-17) and the optimum γ that slycot estimates is not attained; with it the
designs are regular (docs/synthesis.md)."""

MAX_HINF_STATES = 64
"""Largest plant (states) an H∞ or LQG design takes: slycot's synthesis runs uninterruptibly and
grows with the cube of the states; designs are meant for modal reductions."""


@dataclass(frozen=True, eq=False)
class _GeneralizedPlant:
    """The scaled H∞ problem: inputs ``[w_gust (m/s), sensor noise (4)], [ũ (2)]``, outputs
    ``[root bending moment / (L₀ l), x / √(2E₀), ũ (2)], [y / y₀ (4)]``, with ``u = diag(L₀, M₀) ũ``."""

    system: control.StateSpace
    input_scale: np.ndarray
    output_scale: np.ndarray

    def close(self, k: control.StateSpace) -> control.StateSpace:
        """The loop from the exogenous inputs to the performance outputs under ``ũ = K ỹ``."""
        p = self.system
        b1, b2 = p.B[:, :5], p.B[:, 5:]
        c1, c2 = p.C[:-4], p.C[-4:]
        d11, d12, d21 = p.D[:-4, :5], p.D[:-4, 5:], p.D[-4:, :5]
        a = np.block([[p.A + b2 @ k.D @ c2, b2 @ k.C], [k.B @ c2, k.A]])
        b = np.vstack([b1 + b2 @ k.D @ d21, k.B @ d21])
        c = np.hstack([c1 + d12 @ k.D @ c2, d12 @ k.C])
        return control.ss(a, b, c, d11 + d12 @ k.D @ d21)


def _generalized_plant(model: Model, airspeed: float, weights: Weights) -> _GeneralizedPlant:
    """The scaled H∞ problem of `model` at airspeed U (m/s); performance outputs the root bending
    moment over L₀ l, the structural state over √(2E₀) (so its square is E/E₀, the LQR's energy term)
    and the scaled effort ũ."""
    plant = gust_plant(model, airspeed)
    energy, y0 = _scales(model, weights)
    a, b, c, d = plant.A, plant.B, plant.C, plant.D
    m, structural = a.shape[0], 2 * model.size
    moment_scale = weights.force * model.parameters.wing.l  # L₀ at the tip, at the root
    su = np.array([weights.force, weights.moment])
    c_energy = HINF_ENERGY_WEIGHT * np.eye(structural, m) / math.sqrt(2 * energy)
    b_w = np.hstack([b[:, 2:], np.zeros((m, 4))])
    c_z = np.vstack([c[4:5] / moment_scale, c_energy, np.zeros((2, m))])
    d_zw = np.zeros((c_z.shape[0], 5))
    d_zw[0, 0] = d[4, 2] / moment_scale
    d_zu = np.vstack([d[4:5, :2] * su / moment_scale, np.zeros((structural, 2)), np.eye(2)])
    d_yw = np.hstack([d[:4, 2:] / y0[:, None], weights.sensor_noise * np.eye(4)])
    system = control.ss(
        a,
        np.hstack([b_w, b[:, :2] * su]),
        np.vstack([c_z, c[:4] / y0[:, None]]),
        np.block([[d_zw, d_zu], [d_yw, np.zeros((4, 2))]]),
    )
    return _GeneralizedPlant(system, su, y0)


def _hinf(model: Model, airspeed: float, weights: Weights) -> tuple[control.StateSpace, float, float]:
    """H∞ controller from ``[w_gust, sensor noise]`` to ``[root bending moment, L_tip, M_tip]`` (scaled):
    the central controller at `HINF_MARGIN` times the optimum, verified by the closed loop's H∞ norm.
    Returns the controller, the verified norm γ and the optimum γ_opt."""
    from slycot import sb10ad, sb10fd
    from slycot.exceptions import SlycotError

    general = _generalized_plant(model, airspeed, weights)
    p = general.system
    n, inputs, outputs = p.nstates, p.ninputs, p.noutputs

    def failed(why: str) -> NumericalError:
        return NumericalError(f"H-infinity synthesis at {airspeed:g} m/s: {why}")

    try:
        optimum = float(sb10ad(n, inputs, outputs, 2, 4, 1e100, p.A, p.B, p.C, p.D, job=1)[0])
        level = HINF_MARGIN * optimum
        ak, bk, ck, dk, _ = sb10fd(n, inputs, outputs, 2, 4, level, p.A, p.B, p.C, p.D)
    except (SlycotError, ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        raise failed(f"{one_line(exc)} ({weights.describe()})") from None
    scaled = control.ss(ak, bk, ck, dk)
    loop = general.close(scaled)
    if np.linalg.eigvals(loop.A).real.max() >= 0:
        raise failed(f"the controller does not stabilize the design model ({weights.describe()})")
    achieved = float(control.norm(loop, p="inf"))
    if not achieved <= level * (1 + 1e-6):
        raise failed(
            f"the closed loop's norm {achieved:.4g} exceeds the design level {level:.4g} ({weights.describe()})"
        )
    # back to physical signals: ũ = K (y / y₀), u = diag(L₀, M₀) ũ, and aeroflex's u = −C(s) y
    su, y0 = general.input_scale, general.output_scale
    controller = _controller(ak, bk / y0, -su[:, None] * ck, -su[:, None] * dk / y0, "hinf")
    return controller, achieved, optimum


def design(
    model: Model,
    method: str,
    *,
    modes: int = 2,
    airspeed: float | None = None,
    weights: Weights | None = None,
) -> Design:
    """Design a controller by `method` on the `modes` lowest in-vacuo modes of the model (its
    parameters and basis order) at airspeed U (m/s, default U_ref); see the module docstring. ``pd`` ignores the reduction and returns the parameter
    set's law.

    Every design is verified: Riccati solutions by their residuals, H∞ by the closed-loop norm, and
    each design against the same design on the plant perturbed by `PERTURBATION` (EI and GJ): a
    design whose reduced closed loop moves by more than `WELL_POSED` relative is refused in one line
    (`NumericalError`), since another machine's round-off would change it."""

    if method not in METHODS:
        raise ParameterError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    weights = weights or Weights()
    parameters, order = model.parameters, model.order
    reduced = Model.build(parameters, order, modes=modes, assembly=model.assembly)  # checks modes against 2N
    airspeed = parameters.airspeed(airspeed)
    reduced.speed_ratio(airspeed)
    if method in ("lqg", "hinf") and reduced.state_size > MAX_HINF_STATES:
        raise ParameterError(
            f"modes = {modes}: a {method} design model has {reduced.state_size} states, more than "
            f"{MAX_HINF_STATES}; design on fewer modes (spillover checks the full models)"
        )
    result = _design_on(reduced, method, airspeed, weights)
    if method != "pd":
        wing = parameters.wing
        nudged = parameters.replace(EI=wing.EI * (1 + PERTURBATION), GJ=wing.GJ * (1 - PERTURBATION))
        _check_well_posed(
            result, _design_on(Model.build(nudged, order, modes=modes), method, airspeed, weights)
        )
    return result


PERTURBATION = 1e-9
"""Relative change of EI and GJ with which `design` checks that a design is well posed."""

WELL_POSED = 1e-4
"""Largest relative change of the reduced closed loop (abscissa, H∞ norm) under `PERTURBATION`."""


def _design_on(reduced: Model, method: str, airspeed: float, weights: Weights) -> Design:
    gamma = optimum = None
    if method == "pd":
        controller = _static(reduced.feedback_gain(), "pd")
    elif method == "lqr":
        gain = _regulator(reduced, airspeed, weights)
        controller = _static(gain @ np.linalg.pinv(reduced.output_matrix), "lqr")
    elif method == "lqg":
        a = reduced.state_matrix(airspeed, closed_loop=False)
        b, c = reduced.state_input_matrix, reduced.output_matrix
        k, ell = _regulator(reduced, airspeed, weights), _estimator(reduced, airspeed, weights)
        controller = _controller(a - b @ k - ell @ c, ell, k, np.zeros((2, 4)), "lqg")
    else:
        controller, gamma, optimum = _hinf(reduced, airspeed, weights)
    return Design(method, reduced.size, airspeed, controller, reduced, gamma, optimum)


def _check_well_posed(design: Design, nudged: Design) -> None:
    """Refuse a design that the perturbed plant changes materially."""
    abscissa = design.reduced_abscissa()
    scale = max(abs(abscissa), 1e-2 * float(design.reduced.frequencies[0]))
    shift = abs(abscissa - nudged.reduced_abscissa()) / scale
    if design.gamma is not None:
        shift = max(shift, abs(design.gamma - nudged.gamma) / design.gamma)
    if not shift <= WELL_POSED:
        raise NumericalError(
            f"{design.method} design at {design.airspeed:g} m/s on {design.modes} mode(s) is ill-posed: a "
            f"relative change of {PERTURBATION:g} in EI and GJ moves its closed loop by {shift:.1e} relative "
            f"(allowed {WELL_POSED:g}); change the weights or the number of modes"
        )


# --- closing a controller on a model ----------------------------------------------------------------


def _loop_blocks(model: Model, controller: control.StateSpace, plant_a: np.ndarray) -> np.ndarray:
    """The closed loop of ``u = −C(s) y`` on a plant matrix of the model (`closed_loop_blocks`)."""
    return closed_loop_blocks(plant_a, model.state_input_matrix, model.output_matrix, controller)


def closed_loop_matrix(
    model: Model, controller: control.StateSpace, airspeed: float | None = None
) -> np.ndarray:
    """State matrix of the plant at airspeed U (m/s) under ``u = −C(s) y``: plant states, then the
    controller's."""
    return _loop_blocks(model, controller, model.state_matrix(airspeed, closed_loop=False))


def closed_loop_family(model: Model, controller: control.StateSpace) -> AffineFamily:
    """The closed loop as a polynomial in the speed ratio (the controller is fixed), for flutter
    searches with `aeroflex.analysis.flutter.family_boundary`."""
    open_family = model.airspeed_family(closed_loop=False)
    a0 = _loop_blocks(model, controller, open_family.a0)
    pad = controller.nstates
    a1, a2 = (np.pad(part, ((0, pad), (0, pad))) for part in (open_family.a1, open_family.a2))
    return AffineFamily(a0, a1, a2, open_family.U_ref, open_family.labels, closed_loop=True)
