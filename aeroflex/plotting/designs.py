"""Pictures of a design checked on models it did not see."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from control import ControlPlot

from .figures import control_plot

__all__ = ["spillover_plot"]


def spillover_plot(items: Sequence, ax: plt.Axes | None = None, *, title: str | None = None) -> ControlPlot:
    """The spectral abscissa of each full model, open loop and with the design closed on it.

    Parameters
    ----------
    items : sequence of Spillover
        Or anything with ``model``, ``open_abscissa`` and ``abscissa`` (1/s).
    ax : matplotlib Axes, optional
    title : str, optional

    Bars right of zero are unstable: a design stable on the modes it saw can destabilise the wing.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 0.6 * len(items) + 2))
    rows = np.arange(len(items))
    opened = ax.barh(rows + 0.2, [s.open_abscissa for s in items], height=0.4, color="0.7", label="open loop")
    closed = ax.barh(
        rows - 0.2, [s.abscissa for s in items], height=0.4, color="tab:blue", label="closed loop"
    )
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_yticks(rows, [s.model for s in items])
    ax.set(xlabel="spectral abscissa (1/s)", title=title or "The design on the full models")
    ax.grid(True, axis="x", alpha=0.3)
    legend = ax.legend(fontsize=8)
    return control_plot([[opened, closed]], [ax], legend)
