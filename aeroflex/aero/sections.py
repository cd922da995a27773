"""What the doublet lattice puts on the wing's sections, against strip theory: the steady lift along the
span (the tip loss) and the unsteady loads of one section in rigid heave and pitch against Theodorsen's
(docs/aerodynamics.md, "Doublet-lattice method")."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from control import ControlPlot

from ..core.errors import ParameterError
from ..core.parallel import ExecutorSpec
from ..core.results import Result
from ..plotting.aero import section_load_plot, span_load_plot
from .dlm import PanelGrid, pressure_matrices, pressure_matrix, surface_motion
from .theodorsen import section_coefficients

__all__ = ["lift_slope", "SpanLoad", "span_load", "SECTION_TERMS", "SectionLoads", "section_loads"]


def lift_slope(grid: PanelGrid, *, mach: float = 0.0) -> float:
    """Steady lift-curve slope C_Lα (per rad) of the grid's wing: the lift of a unit wash on every
    panel over the dynamic pressure and the area the grid covers (`span_load`)."""
    return span_load(grid, mach=mach).lift_slope


@dataclass(frozen=True, eq=False)
class SpanLoad(Result):
    """The steady lift along the span of a unit angle of attack (`span_load`).

    Attributes
    ----------
    y : ndarray
        Mid-span of each spanwise strip of panels on the right half, m.
    section_lift_slope : ndarray
        The section's c_l per radian there: its lift over q, its chord and its width.
    lift_slope : float
        The wing's C_Lα per radian.
    strip_slope : float
        What strip theory puts at every station, per radian (no tip loss).
    span : float
        Half span l, m.
    """

    y: np.ndarray
    section_lift_slope: np.ndarray
    lift_slope: float
    strip_slope: float
    span: float

    def to_pandas(self) -> pd.DataFrame:
        """``y`` (m) and ``section_lift_slope`` (1/rad)."""
        return pd.DataFrame({"y": self.y, "section_lift_slope": self.section_lift_slope})

    def to_dict(self) -> dict:
        """``lift_slope``, ``strip_slope``, ``y`` and ``section_lift_slope``."""
        return {
            "lift_slope": self.lift_slope,
            "strip_slope": self.strip_slope,
            "y": self.y.tolist(),
            "section_lift_slope": self.section_lift_slope.tolist(),
        }

    def plot(self, ax=None, *, label: str | None = None, title: str | None = None) -> ControlPlot:
        """The section lift slope against y/l with strip theory's (`aeroflex.plotting.aero.span_load_plot`)."""
        return span_load_plot(self, ax, label=label, title=title)


def span_load(grid: PanelGrid, *, mach: float = 0.0, strip_slope: float = 2 * math.pi) -> SpanLoad:
    """The vortex lattice's lift along the span of the grid's wing at a unit angle of attack, against
    strip theory's `strip_slope` (1/rad): where the air flows round the tip, the lift falls."""
    q = pressure_matrix(grid, mach=mach)
    g = grid.aerogrid
    lift = (q @ np.ones(grid.size)) * g["A"]
    right = g["offset_k"][:, 1] > 0
    y = g["offset_k"][right, 1]
    stations, index = np.unique(np.round(y, 12), return_inverse=True)
    section = np.bincount(index, lift[right]) / np.bincount(index, g["A"][right])
    return SpanLoad(
        stations, section, float(lift.sum() / g["A"].sum()), float(strip_slope), grid.planform.span
    )


SECTION_TERMS = ("lift / heave", "lift / pitch", "moment / heave", "moment / pitch")
"""The four section loads of `SectionLoads`, in the order of its flattened (row, column) pairs."""


@dataclass(frozen=True, eq=False)
class SectionLoads(Result):
    """The unsteady loads of one spanwise strip of panels in rigid harmonic heave and pitch, against
    Theodorsen's two-dimensional ones (`section_loads`).

    Attributes
    ----------
    reduced_frequencies : ndarray, shape (K,)
        k = ωb/U.
    lattice, theodorsen : ndarray of complex, shape (K, 2, 2)
        Rows c_l (up) and c_m about the elastic axis (nose up); columns heave of one semichord (up) and
        pitch of one radian (nose up), as `aeroflex.aero.theodorsen.section_coefficients`.
    y : float
        Mid-span of the strip, m.
    aspect_ratio : float
        Of the whole wing.
    """

    reduced_frequencies: np.ndarray
    lattice: np.ndarray
    theodorsen: np.ndarray
    y: float
    aspect_ratio: float

    terms = SECTION_TERMS

    def error(self) -> np.ndarray:
        """``|lattice − theodorsen|`` over the largest Theodorsen load of the same row, shape (K, 2, 2)."""
        scale = np.abs(self.theodorsen).max(axis=2, keepdims=True)
        return np.abs(self.lattice - self.theodorsen) / scale

    def to_pandas(self) -> pd.DataFrame:
        """One row per k and term: ``term``, ``k``, ``lattice`` and ``theodorsen`` (complex), their
        ``magnitude_ratio`` and ``phase_difference`` (deg), and the relative ``error``."""
        count = self.reduced_frequencies.size
        lattice, theory = self.lattice.reshape(count, 4), self.theodorsen.reshape(count, 4)
        with np.errstate(invalid="ignore"):  # the heave loads vanish at k = 0: ratio and phase undefined
            ratio, phase = np.abs(lattice) / np.abs(theory), np.degrees(np.angle(lattice / theory))
        return pd.DataFrame(
            {
                "term": np.tile(SECTION_TERMS, count),
                "k": np.repeat(self.reduced_frequencies, 4),
                "lattice": lattice.ravel(),
                "theodorsen": theory.ravel(),
                "magnitude_ratio": ratio.ravel(),
                "phase_difference": phase.ravel(),
                "error": self.error().reshape(count, 4).ravel(),
            }
        )

    def to_dict(self) -> dict:
        """``y``, ``aspect_ratio``, ``reduced_frequencies`` and per term the real and imaginary parts of
        both loads and the error."""
        count = self.reduced_frequencies.size
        lattice, theory = self.lattice.reshape(count, 4), self.theodorsen.reshape(count, 4)
        error = self.error().reshape(count, 4)
        return {
            "y": self.y,
            "aspect_ratio": self.aspect_ratio,
            "reduced_frequencies": self.reduced_frequencies.tolist(),
            "terms": {
                name: {
                    "lattice_real": lattice[:, i].real.tolist(),
                    "lattice_imag": lattice[:, i].imag.tolist(),
                    "theodorsen_real": theory[:, i].real.tolist(),
                    "theodorsen_imag": theory[:, i].imag.tolist(),
                    "error": error[:, i].tolist(),
                }
                for i, name in enumerate(SECTION_TERMS)
            },
        }

    def plot(self, ax=None, *, title: str | None = None) -> ControlPlot:
        """Magnitude and phase of the four loads over k, the lattice's (markers) on Theodorsen's (lines)
        (`aeroflex.plotting.aero.section_load_plot`)."""
        return section_load_plot(self, ax, title=title)


def section_loads(
    grid: PanelGrid,
    reduced_frequencies,
    *,
    elastic_axis: float,
    station: float = 0.0,
    semichord: float | None = None,
    cache: bool = True,
    executor: ExecutorSpec = None,
    progress: bool = False,
) -> SectionLoads:
    """The lift and moment of the strip of panels at `station` (a fraction of the half span, 0 the plane
    of symmetry) while the whole wing heaves and pitches rigidly about the `elastic_axis` (Theodorsen's
    a), against Theodorsen's section loads, at reduced frequencies k = ωb/U (b the `semichord`, default
    half the root chord) and Mach 0. As the aspect ratio grows the two meet: the test of the coupling's
    signs and phases section by section (docs/aerodynamics.md)."""
    if not (math.isfinite(station) and 0 <= station <= 1):
        raise ParameterError(f"station = {station!r}: must be a fraction of the half span in [0, 1]")
    planform, g = grid.planform, grid.aerogrid
    b = 0.5 * planform.root_chord if semichord is None else semichord
    ks = np.atleast_1d(np.asarray(reduced_frequencies, dtype=float))
    pressures = pressure_matrices(grid, ks, semichord=b, cache=cache, executor=executor, progress=progress)
    width = planform.span / grid.spanwise
    y = (min(int(station * grid.spanwise), grid.spanwise - 1) + 0.5) * width
    strip = np.isclose(g["offset_l"][:, 1], y)
    ones = np.ones((grid.size, 1))
    z, slope = surface_motion(b * ones, ones, planform, elastic_axis, g["offset_j"])
    chord = float(planform.chord(y))
    axis = float(planform.axis(y, elastic_axis))
    arm = g["offset_l"][strip, 0] - axis
    loads = []
    for k, q in zip(ks, pressures):
        force = (q[strip] @ -(slope + 1j * (k / b) * z)) * g["A"][strip, None]  # per q, shape (panels, 2)
        loads.append([force.sum(axis=0) / (width * chord), -(arm @ force) / (width * chord**2)])
    return SectionLoads(ks, np.array(loads), section_coefficients(ks, elastic_axis), y, planform.aspect_ratio)
