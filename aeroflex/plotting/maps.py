"""Maps of the spectral abscissa over a grid of gains and airspeeds."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from control import ControlPlot

from .figures import control_plot

__all__ = ["abscissa_map_plot"]

_AXIS_LABELS = {
    "airspeed": "airspeed U (m/s)",
    "k1": "k1 (N·s/m)",
    "k2": "k2 (N·m·s/rad)",
    "eps1": "ε1 (1/s)",
    "eps2": "ε2 (1/s)",
}


def abscissa_map_plot(data, ax: plt.Axes | None = None) -> ControlPlot:
    """The spectral abscissa against the one or two grid variables that vary.

    One variable: a curve; two: a colour map with the zero contour (the stability boundary).

    Returns
    -------
    control.ControlPlot
    """
    varying = data.varying
    if not 1 <= len(varying) <= 2:
        raise ValueError(
            f"abscissa map varies {len(varying)} variables ({', '.join(varying)}): can draw 1 or 2"
        )
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5))
    if len(varying) == 1:
        x = getattr(data, varying[0]).ravel()
        order = np.argsort(x)
        lines = ax.plot(x[order], data.abscissa.ravel()[order], "-")
        ax.axhline(0.0, color="grey", lw=0.8)
        ax.set(xlabel=_AXIS_LABELS[varying[0]], ylabel="spectral abscissa (1/s)")
    else:
        x, y = (np.squeeze(getattr(data, name)) for name in varying)
        z = np.squeeze(data.abscissa)
        mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis_r")
        ax.figure.colorbar(mesh, ax=ax, label="spectral abscissa (1/s)")
        if z.min() < 0 < z.max():
            ax.contour(x, y, z, levels=[0.0], colors="w", linewidths=1.2)
        lines = [mesh]
        ax.set(xlabel=_AXIS_LABELS[varying[0]], ylabel=_AXIS_LABELS[varying[1]])
    ax.set_title("Spectral abscissa, " + ("closed loop" if data.closed_loop else "open loop"))
    ax.grid(True, alpha=0.3)
    return control_plot([lines], [ax])
