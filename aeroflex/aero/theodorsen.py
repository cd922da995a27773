"""Theodorsen's and Sears' functions, and rational approximations of C(k) for the time domain.

In the time domain C(k) becomes a rational function of s̄ = s b / U, ``C∞ + Σ Aᵢ/(s̄ + βᵢ)``: R. T.
Jones' form of the Wagner function (two lags), or a least-squares fit to the exact C(k) with more
lags (`fit_lags`). Küssner's function takes the same form for the gust (docs/aerodynamics.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd
import scipy.optimize
import scipy.special
from control import ControlPlot

from ..core.errors import ParameterError
from ..core.results import Result
from ..parameters import MAX_LAGS
from ..plotting.aero import lag_error_plot
from .rational import real_least_squares

__all__ = [
    "theodorsen",
    "section_coefficients",
    "LagErrors",
    "lag_errors",
    "RationalLag",
    "JONES",
    "KUSSNER",
    "sears",
    "fit_lags",
    "lag_approximation",
    "MAX_LAGS",
]


def theodorsen(k) -> np.ndarray:
    """Theodorsen's function ``C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k))`` at reduced frequencies k ≥ 0.

    C(0) = 1 (the limit) and C(∞) = ½.
    """
    k = np.asarray(k, dtype=float)
    out = np.ones(k.shape, dtype=complex)
    positive = k > 0
    kp = k[positive]
    h1, h0 = scipy.special.hankel2(1, kp), scipy.special.hankel2(0, kp)
    out[positive] = h1 / (h1 + 1j * h0)
    return out


def section_coefficients(k, elastic_axis: float) -> np.ndarray:
    """Theodorsen's lift and moment coefficients of a section in rigid harmonic motion, shape (K, 2, 2).

    Rows: lift c_l = L / (q c) (up) and moment c_m = M / (q c²) about the elastic axis (nose up), q the
    dynamic pressure and c = 2b the chord. Columns: heave z = b (up, one semichord) and pitch α = 1 rad
    (nose up). ``elastic_axis`` is Theodorsen's a (semichords aft of mid-chord); k = ωb/U.
    docs/aerodynamics.md gives the formulas; at k = 0 they are 2π and π(½ + a) per radian of pitch.
    """
    k = np.atleast_1d(np.asarray(k, dtype=float))
    a, c = elastic_axis, theodorsen(k)
    wash = 1 + (0.5 - a) * 1j * k  # three-quarter-chord downwash of the pitch, over U
    lift = [np.pi * k**2 - 2j * np.pi * k * c, np.pi * (1j * k + a * k**2) + 2 * np.pi * c * wash]
    moment = [
        0.5 * np.pi * a * k**2 - np.pi * (0.5 + a) * 1j * k * c,
        0.5 * np.pi * ((0.125 + a**2) * k**2 - (0.5 - a) * 1j * k) + np.pi * (0.5 + a) * c * wash,
    ]
    return np.moveaxis(np.array([lift, moment]), -1, 0)


@dataclass(frozen=True, eq=False)
class RationalLag:
    """``C(s̄) ≈ C∞ + Σ Aᵢ / (s̄ + βᵢ)`` in the non-dimensional Laplace variable s̄ = s b / U.

    Attributes
    ----------
    c_inf : float
    gains, poles : ndarray
        Aᵢ and βᵢ > 0.
    name : str
    """

    c_inf: float
    gains: np.ndarray
    poles: np.ndarray
    name: str

    def __call__(self, k) -> np.ndarray:
        """The approximation at s̄ = i k."""
        sbar = 1j * np.asarray(k, dtype=float)[..., None]
        return self.c_inf + np.sum(self.gains / (sbar + self.poles), axis=-1)

    def indicial(self, tau) -> np.ndarray:
        """The indicial response in the time τ = U t / b, ``C∞ + Σ (Aᵢ/βᵢ)(1 − e^{−βᵢτ})``: Wagner's
        function for the lags of C(k), Küssner's for `KUSSNER`."""
        tau = np.asarray(tau, dtype=float)[..., None]
        return self.c_inf + np.sum(self.gains / self.poles * (1 - np.exp(-self.poles * tau)), axis=-1)

    @property
    def count(self) -> int:
        """Number of lag terms."""
        return self.poles.size


JONES = RationalLag(0.5, np.array([0.165 * 0.0455, 0.335 * 0.3]), np.array([0.0455, 0.3]), "R. T. Jones")
"""R. T. Jones' Wagner function φ(τ) ≈ 1 − 0.165 e^(−0.0455 τ) − 0.335 e^(−0.3 τ)."""

KUSSNER = RationalLag(0.0, np.array([0.5 * 0.13, 0.5]), np.array([0.13, 1.0]), "R. T. Jones (Küssner)")
"""R. T. Jones' Küssner function ψ(τ) ≈ 1 − 0.5 e^(−0.13 τ) − 0.5 e^(−τ): the circulatory lift of a
sharp-edged gust whose front reaches the leading edge at τ = 0, as a fraction of its steady value."""


def sears(k) -> np.ndarray:
    """Sears' function ``S(k) = [J₀(k) − i J₁(k)] C(k) + i J₁(k)`` at reduced frequencies k ≥ 0: the lift
    of a sinusoidal gust referred to the gust velocity at mid-chord (S(0) = 1). Referred to the leading
    edge, as Küssner's function is, it is ``S(k) e^{−ik}``."""
    k = np.asarray(k, dtype=float)
    j0, j1 = scipy.special.j0(k), scipy.special.j1(k)
    return (j0 - 1j * j1) * theodorsen(k) + 1j * j1


FIT_RANGE = (0.0, 2.0)
"""Reduced frequencies of the least-squares fit: flutter of wings lies well inside (Goland: k ≈ 0.47)."""


def _fit_gains(poles: np.ndarray, k: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Aᵢ of the least-squares fit for fixed poles, with C∞ = 1 − Σ Aᵢ/βᵢ; and the residual."""
    design = 1.0 / (1j * k[:, None] + poles) - 1.0 / poles
    rhs = target - 1.0
    gains = real_least_squares(design, rhs)
    residual = design @ gains - rhs
    return gains, np.concatenate([residual.real, residual.imag])


@lru_cache(maxsize=16)
def fit_lags(count: int) -> RationalLag:
    """A least-squares fit of C(k) on `FIT_RANGE` (400 reduced frequencies) with `count` lags,
    exact at k = 0 (C∞ + Σ Aᵢ/βᵢ = 1).

    For given poles βᵢ the gains solve a linear least-squares problem; the poles themselves are
    optimised in log βᵢ (variable projection, from a logarithmic spread over [0.04, 1]).
    """
    if not 1 <= count <= MAX_LAGS:
        raise ParameterError(f"lags = {count}: must be an integer from 1 to {MAX_LAGS} (0 for Jones)")
    k = np.linspace(*FIT_RANGE, 400)
    target = theodorsen(k)
    start = np.log(np.geomspace(0.04, 1.0, count))
    found = scipy.optimize.least_squares(
        lambda log_poles: _fit_gains(np.exp(log_poles), k, target)[1],
        start,
        bounds=(np.log(1e-4), np.log(10.0)),
    )
    poles = np.sort(np.exp(found.x))
    gains, _ = _fit_gains(poles, k, target)
    return RationalLag(float(1.0 - np.sum(gains / poles)), gains, poles, f"least-squares fit, {count} lags")


def lag_approximation(lags: int) -> RationalLag:
    """Jones' form for ``lags = 0``, else `fit_lags`."""
    return JONES if lags == 0 else fit_lags(int(lags))


@dataclass(frozen=True, eq=False)
class LagErrors(Result):
    """How far rational approximations lie from Theodorsen's function (`lag_errors`).

    Attributes
    ----------
    k : ndarray, shape (K,)
        Reduced frequencies k = ωb/U.
    names : tuple of str
    lags : tuple of int
        Lag states of each approximation.
    errors : ndarray, shape (forms, K)
        ``|C_approx(ik) − C(k)|``.
    """

    k: np.ndarray
    names: tuple[str, ...]
    lags: tuple[int, ...]
    errors: np.ndarray

    def to_pandas(self) -> pd.DataFrame:
        """One row per approximation: ``approximation, lags, max_error`` (over `k`)."""
        return pd.DataFrame(
            {"approximation": self.names, "lags": self.lags, "max_error": self.errors.max(axis=1)}
        )

    def to_dict(self) -> dict:
        """``k_range`` and per approximation its ``lags`` and ``max_error``."""
        rows = self.to_pandas().set_index("approximation")
        return {"k_range": [float(self.k.min()), float(self.k.max())]} | {
            name: {"lags": int(row.lags), "max_error": float(row.max_error)} for name, row in rows.iterrows()
        }

    def plot(self, ax=None, *, title: str | None = None) -> ControlPlot:
        """The error against k (`aeroflex.plotting.aero.lag_error_plot`)."""
        return lag_error_plot(self, ax, title=title)


def lag_errors(forms, k=None) -> LagErrors:
    """``|C_approx(ik) − C(k)|`` of each `RationalLag` in `forms` at reduced frequencies `k` (default 401
    points on the fit range `FIT_RANGE`)."""
    k = np.linspace(*FIT_RANGE, 401) if k is None else np.asarray(k, dtype=float)
    exact = theodorsen(k)
    errors = np.array([np.abs(form(k) - exact) for form in forms])
    return LagErrors(k, tuple(f.name for f in forms), tuple(f.count for f in forms), errors)
