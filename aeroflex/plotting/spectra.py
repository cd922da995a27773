"""Eigenvalues in the complex plane, with the Kelvin–Voigt lines where the spectrum accumulates."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from control import ControlPlot

from .figures import control_plot

__all__ = ["spectrum_plot"]

_CUTOFF_GID = "aeroflex-kelvin-voigt"


def spectrum_plot(
    data, ax: plt.Axes | None = None, *, label: str | None = None, title: str | None = None, **style
) -> ControlPlot:
    """The eigenvalues of a spectrum as points in the complex plane.

    Parameters
    ----------
    data : Spectrum
        Or anything with its attributes ``eigenvalues``, ``closed_loop``, ``order`` and ``cutoff``.
    ax : matplotlib Axes, optional
        Draw into it (several spectra on one axes compose a comparison); default a new figure.
    label : str, optional
        Legend entry (default: open or closed loop and N).
    title : str, optional
    **style
        Matplotlib line style of the points (default: circles for the closed loop, crosses for the
        open loop).

    Where the spectrum has a finite Kelvin–Voigt cutoff −1/(2η), its line and the accumulation line
    −1/η are drawn once per axes, and the view shows from 5 times the cutoff to the imaginary axis.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 6))
    values = np.asarray(data.eigenvalues)
    loop = "closed loop" if data.closed_loop else "open loop"
    default = dict(marker="o", mfc="none") if data.closed_loop else dict(marker="x")
    style = default | {"ls": "none"} | style
    lines = ax.plot(values.real, values.imag, label=label or f"{loop}, N = {data.order}", **style)
    cutoff = data.cutoff
    if np.isfinite(cutoff) and not any(line.get_gid() == _CUTOFF_GID for line in ax.lines):
        ax.axvline(2 * cutoff, color="tab:red", lw=0.8, ls="--", label="−1/η (accumulation)", gid=_CUTOFF_GID)
        ax.axvline(cutoff, color="tab:green", lw=0.8, ls=":", label="−1/(2η)", gid=_CUTOFF_GID)
        ax.set_xlim(5 * cutoff, 0.2 * abs(cutoff))
    ax.set(xlabel="Re λ (1/s)", ylabel="Im λ (1/s)", title=title or ax.get_title() or "Eigenvalues")
    ax.grid(True, alpha=0.3)
    legend = ax.legend(fontsize=8)
    return control_plot([lines], [ax], legend)
