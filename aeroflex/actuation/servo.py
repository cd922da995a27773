"""Servos: the state-space block from a flap's command to its deflection (docs/flaps.md).

The flap's unsteady loads take its deflection δ, rate δ̇ and acceleration δ̈, so a servo must give
all three from its state and command: ``δ = C x``, ``δ̇ = CA x`` and ``δ̈ = CA² x + CAB u``, which needs a
block without feedthrough whose first Markov parameter CB vanishes (relative degree two or more).
"""

from __future__ import annotations

from collections.abc import Mapping

import control
import numpy as np

from ..core.errors import ParameterError
from ..spanwise import Flap

__all__ = ["servo_block", "servo_blocks", "kinematics"]


def servo_block(flap: Flap, servo: control.StateSpace | None = None) -> control.StateSpace:
    """The servo of `flap`: `servo` (a single-input, single-output `control.StateSpace` from the command
    to the deflection, both rad) or the second-order block ``g ω²/(s² + 2ζωs + ω²)`` of the flap's
    `Flap.servo` bandwidth ω and damping ζ and its `Flap.servo_gain` g (default 1)."""
    if servo is None:
        bandwidth, damping, _ = flap.servo
        gain = 1.0 if flap.servo_gain is None else float(flap.servo_gain)
        a = np.array([[0.0, 1.0], [-(bandwidth**2), -2.0 * damping * bandwidth]])
        return control.ss(a, [[0.0], [gain * bandwidth**2]], [[1.0, 0.0]], [[0.0]], name=f"servo_{flap.name}")
    if not isinstance(servo, control.StateSpace) or servo.ninputs != 1 or servo.noutputs != 1:
        raise ParameterError(
            f"servo of flap {flap.name}: need a control.StateSpace with one input and one output"
        )
    markov = float(np.abs(servo.C @ servo.B).max()) if servo.nstates else 0.0
    if (
        servo.nstates < 2
        or np.any(servo.D != 0)
        or markov > 1e-12 * max(1.0, float(np.abs(servo.C @ servo.A @ servo.B).max()))
    ):
        raise ParameterError(
            f"servo of flap {flap.name}: the flap's loads need its rate and acceleration, so the servo must have no "
            "feedthrough (D = 0) and CB = 0 (relative degree two or more), e.g. a second-order block"
        )
    if not np.isfinite(servo.A).all() or np.linalg.eigvals(servo.A).real.max() >= 0:
        raise ParameterError(f"servo of flap {flap.name}: its state matrix must be finite and stable")
    return servo


def servo_blocks(flaps, servos: Mapping[str, control.StateSpace] | None = None) -> list[control.StateSpace]:
    """`servo_block` of each flap, with the blocks of `servos` (by flap name) where given."""
    servos = dict(servos or {})
    unknown = sorted(set(servos) - {f.name for f in flaps})
    if unknown:
        names = ", ".join(f.name for f in flaps) or "none"
        raise ParameterError(
            f"servos: {', '.join(unknown)} is not a flap of the parameter set (its flaps: {names})"
        )
    return [servo_block(flap, servos.get(flap.name)) for flap in flaps]


def kinematics(servo: control.StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Rows ``C``, ``CA``, ``CA²`` of the deflection, rate and acceleration on the servo's state, and the
    acceleration's feedthrough CAB of the command."""
    c, a, b = servo.C[0], servo.A, servo.B[:, 0]
    return c, c @ a, c @ a @ a, float(c @ a @ b)
