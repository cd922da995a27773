"""Pictures of the aerodynamic models: how far each rational approximation lies from C(k)."""

from __future__ import annotations

import matplotlib.pyplot as plt
from control import ControlPlot

from .figures import control_plot

__all__ = ["lag_error_plot"]


def lag_error_plot(data, ax: plt.Axes | None = None, *, title: str | None = None) -> ControlPlot:
    """``|C_approx(ik) − C(k)|`` of each approximation against the reduced frequency (log scale).

    Parameters
    ----------
    data : LagErrors
        Or anything with ``k`` (the reduced frequencies), ``names`` and ``errors`` (one row per name).
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    shown = data.k > 0  # C(0) = 1 is exact for every fit: no point on a log scale
    lines = []
    for name, error in zip(data.names, data.errors):
        lines += ax.semilogy(data.k[shown], error[shown], label=name)
    ax.set(
        xlabel="reduced frequency k = ωb/U",
        ylabel="|C_approx(ik) − C(k)|",
        title=title or "Rational approximations of C(k)",
    )
    ax.grid(True, which="both", alpha=0.3)
    legend = ax.legend(fontsize=8)
    return control_plot([lines], [ax], legend)
