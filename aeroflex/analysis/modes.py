"""The shape of a mode of the state-space model along the span: bending and twist with their phase."""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from control import ControlPlot
from matplotlib.animation import FuncAnimation

from ..core.results import Result
from ..model import Model
from ..plotting.modes import mode_animation, mode_shape_plot
from ..spanwise import along_span

__all__ = ["ModeShape", "mode_shape"]


@dataclass(frozen=True, eq=False)
class ModeShape(Result):
    """A mode along the span (`mode_shape`), normalised to a peak bending of 1.

    Attributes
    ----------
    y : ndarray
        Span stations, m.
    bending, twist : ndarray of complex
        ω and φ of the mode at the stations (twist in rad per unit of normalised bending).
    airspeed : float
        m/s.
    frequency : float
        ``|Im λ|`` of the mode, rad/s.
    eigenvalue : complex
        1/s.
    semichord : float
        Half the chord, m (0 where the parameter set has no chord).
    elastic_axis : float
        Theodorsen's a.
    """

    y: np.ndarray
    bending: np.ndarray
    twist: np.ndarray
    airspeed: float
    frequency: float
    eigenvalue: complex
    semichord: float
    elastic_axis: float

    def to_pandas(self) -> pd.DataFrame:
        """Columns ``y, bending_amplitude, twist_amplitude, phase_deg`` (twist against bending)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            phase = np.degrees(np.angle(self.twist / self.bending))
        return pd.DataFrame(
            {
                "y": self.y,
                "bending_amplitude": np.abs(self.bending),
                "twist_amplitude": np.abs(self.twist),
                "phase_deg": phase,
            }
        )

    def to_dict(self) -> dict:
        """``airspeed, frequency, eigenvalue`` (real, imag) and the table's columns as lists."""
        columns = {name: column.tolist() for name, column in self.to_pandas().items()}
        value = {"real": float(self.eigenvalue.real), "imag": float(self.eigenvalue.imag)}
        return {"airspeed": self.airspeed, "frequency": self.frequency, "eigenvalue": value} | columns

    def plot(self, ax: plt.Axes | None = None) -> ControlPlot:
        """Amplitude and phase along the span (`aeroflex.plotting.modes.mode_shape_plot`)."""
        return mode_shape_plot(self, ax)

    def animate(self, frames: int = 40, *, title: str | None = None) -> FuncAnimation:
        """One cycle in motion (`aeroflex.plotting.modes.mode_animation`)."""
        return mode_animation(self, frames, title=title)


def mode_shape(
    model: Model, airspeed: float | None = None, *, near: complex, closed_loop: bool = True, points: int = 61
) -> ModeShape:
    """The mode of the state matrix at airspeed U (m/s) whose eigenvalue lies nearest `near` (1/s), on
    `points` span stations."""
    p = model.parameters
    airspeed = p.airspeed(airspeed)
    values, vectors = np.linalg.eig(model.state_matrix(airspeed, closed_loop=closed_loop))
    j = int(np.argmin(np.abs(values - near)))
    vector = vectors[:, j]
    y = np.linspace(0.0, p.wing.l, points)
    bending, twist = (
        np.asarray(re) + 1j * np.asarray(im)
        for re, im in zip(model.fields(vector.real, y), model.fields(vector.imag, y))
    )
    scale = 1.0 / np.abs(bending).max()
    return ModeShape(
        y,
        bending * scale,
        twist * scale,
        airspeed,
        abs(values[j].imag),
        complex(values[j]),
        p.aero.reference_semichord,
        float(along_span(p.aero.elastic_axis, 0.0)),  # the root's, where they vary
    )
