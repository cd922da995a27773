"""Pictures of the analyses. Computation lives elsewhere; these functions only draw its results."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from .io import write_bytes
from .locus import AirspeedLocus, GainLocus
from .spectrum import damping_ratio

__all__ = ["plot_gain_locus", "plot_airspeed_locus", "save_figure"]


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 120) -> None:
    """Save a figure as PNG under a temporary name, then rename; closes the figure."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    write_bytes(path, buffer.getvalue())


def _view(points: np.ndarray, left: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits that show the points right of `left` with |Im| up to ten times |left|."""
    shown = points[np.isfinite(points) & (points.real > left) & (np.abs(points.imag) <= 10 * abs(left))]
    if shown.size == 0:
        shown = points[np.isfinite(points)]
    re_lo, re_hi = min(shown.real.min(), left), max(shown.real.max(), 0.0)
    im = max(np.abs(shown.imag).max(), 1.0)
    pad = 0.08 * (re_hi - re_lo + 1e-12)
    return (re_lo - pad, re_hi + pad), (-1.3 * im, 1.3 * im)


def plot_gain_locus(data: GainLocus, ax: plt.Axes | None = None, *, left: float | None = None) -> plt.Axes:
    """Branches of a gain locus with the open-loop poles (×), zeros (○) and design point (★).

    Parameters
    ----------
    data : GainLocus
    ax : matplotlib Axes, optional
    left : float, optional
        Leftmost real part shown, 1/s (default: 3 times the Kelvin–Voigt cutoff −1/(2η), or without
        Kelvin–Voigt damping 1.5 times the leftmost of the eight slowest design poles).
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    design = data.design_poles
    if left is None:
        slowest = design[np.argsort(np.abs(design))[:8]]
        left = 3.0 * data.cutoff if np.isfinite(data.cutoff) else 1.5 * min(slowest.real.min(), -1.0)
    left = float(left)
    xlim, ylim = _view(np.concatenate([data.poles, design]), left)
    for b in range(data.loci.shape[1]):
        branch = data.loci[:, b]
        ax.plot(branch.real, branch.imag, "-", lw=1.0, color="tab:blue", alpha=0.8)
        inside = np.flatnonzero(
            (branch.real > xlim[0]) & (branch.real < xlim[1]) & (np.abs(branch.imag) < ylim[1])
        )
        if inside.size > 2:  # direction of growing gain
            k = inside[len(inside) // 2]
            ax.annotate(
                "",
                xy=(branch[k + 1].real, branch[k + 1].imag),
                xytext=(branch[k].real, branch[k].imag),
                arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.0),
            )
    ax.plot(data.poles.real, data.poles.imag, "x", color="k", ms=7, label="open loop (κ = 0)")
    ax.plot(data.zeros.real, data.zeros.imag, "o", mfc="none", color="tab:green", ms=7, label="zeros (κ → ∞)")
    ax.plot(
        design.real,
        design.imag,
        "*",
        color="tab:red",
        ms=11,
        label=f"design ({data.vary} = {data.design_gain:g})",
    )
    ax.axvline(0.0, color="grey", lw=0.8)
    ax.set(
        xlim=xlim,
        ylim=ylim,
        xlabel="Re λ (1/s)",
        ylabel="Im λ (1/s)",
        title=f"Root locus against {data.vary} ({data.relative_degree} branch(es) to infinity)",
    )
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return ax


def plot_airspeed_locus(locus: AirspeedLocus, *, modes: int = 6) -> plt.Figure:
    """Eigenvalue branches against airspeed and the V-g-f view (damping ratio and frequency).

    Parameters
    ----------
    locus : AirspeedLocus
    modes : int
        Draw the relevant branches of at most this many distinct starting modes (lowest first).
    """
    fig, (ax_z, ax_g, ax_f) = plt.subplots(1, 3, figsize=(16, 5))
    columns = np.flatnonzero(locus.relevant)
    columns = columns[np.argsort(np.abs(locus.values[0, columns]))][:modes]
    u = locus.airspeed
    for b in columns:
        branch = locus.values[:, b]
        (line,) = ax_z.plot(branch.real, branch.imag, "-", lw=1.3, label=locus.labels[b])
        ax_z.plot(branch.real[0], branch.imag[0], "o", color=line.get_color(), ms=4)
        ax_z.plot(branch.real[-1], branch.imag[-1], ">", color=line.get_color(), ms=5)
        ax_g.plot(u, damping_ratio(branch), "-", color=line.get_color(), label=locus.labels[b])
        ax_f.plot(u, branch.imag, "-", color=line.get_color(), label=locus.labels[b])
    loop = "closed loop" if locus.closed_loop else "open loop"
    ax_z.axvline(0.0, color="grey", lw=0.8)
    ax_z.set(
        xlabel="Re λ (1/s)",
        ylabel="Im λ (1/s)",
        title=f"Eigenvalues against airspeed, {loop} (○ start, ▷ end)",
    )
    ax_g.axhline(0.0, color="grey", lw=0.8)
    ax_g.set(xlabel="airspeed U (m/s)", ylabel="damping ratio ζ", title="V-g: damping ratio")
    ax_f.set(
        xlabel="airspeed U (m/s)", ylabel="frequency Im λ (rad/s)", title="V-f: frequency", ylim=(0, None)
    )
    for ax in (ax_z, ax_g, ax_f):
        ax.grid(True, alpha=0.3)
    ax_g.legend(fontsize=8)
    fig.tight_layout()
    return fig
