"""What every plot shares: python-control's `ControlPlot` for a row of axes, and PNG bytes of a figure."""

from __future__ import annotations

import io

import matplotlib.pyplot as plt
import numpy as np
from control import ControlPlot

__all__ = ["figure_png", "control_plot"]


def figure_png(fig: plt.Figure, dpi: int = 120) -> bytes:
    """The figure as PNG bytes; closes the figure."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buffer.getvalue()


def control_plot(lines: list[list], axes: list[plt.Axes], legend=None) -> ControlPlot:
    """python-control's plot result for one row of axes: an object array of line lists per axes."""
    array = np.empty((1, len(axes)), dtype=object)
    for j, group in enumerate(lines):
        array[0, j] = group
    return ControlPlot(array, np.array([axes], dtype=object), axes[0].figure, legend)
