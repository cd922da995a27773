"""Pictures of the analyses. Computation lives elsewhere; these functions only draw its results."""

from __future__ import annotations

import io
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from control import ControlPlot

from .locus import AirspeedLocus, GainLocus
from .spectrum import damping_ratio

if TYPE_CHECKING:
    from .gusts import GustHistory, Turbulence
    from .sweep import AbscissaMap

__all__ = [
    "gain_locus_plot",
    "airspeed_locus_plot",
    "abscissa_map_plot",
    "gust_history_plot",
    "load_psd_plot",
    "figure_png",
]


def figure_png(fig: plt.Figure, dpi: int = 120) -> bytes:
    """The figure as PNG bytes; closes the figure."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buffer.getvalue()


def _control_plot(lines: list[list], axes: list[plt.Axes], legend=None) -> ControlPlot:
    """python-control's plot result for one row of axes: an object array of line lists per axes."""
    array = np.empty((1, len(axes)), dtype=object)
    for j, group in enumerate(lines):
        array[0, j] = group
    return ControlPlot(array, np.array([axes], dtype=object), axes[0].figure, legend)


def _view(points: np.ndarray, left: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits that show the points right of `left` with |Im| up to ten times |left|."""
    shown = points[np.isfinite(points) & (points.real > left) & (np.abs(points.imag) <= 10 * abs(left))]
    if shown.size == 0:
        shown = points[np.isfinite(points)]
    re_lo, re_hi = min(shown.real.min(), left), max(shown.real.max(), 0.0)
    im = max(np.abs(shown.imag).max(), 1.0)
    pad = 0.08 * (re_hi - re_lo + 1e-12)
    return (re_lo - pad, re_hi + pad), (-1.3 * im, 1.3 * im)


def gain_locus_plot(data: GainLocus, ax: plt.Axes | None = None, *, left: float | None = None) -> ControlPlot:
    """Branches of a gain locus with the open-loop poles (×), zeros (○) and design point (★).

    Parameters
    ----------
    data : GainLocus
    ax : matplotlib Axes, optional
    left : float, optional
        Leftmost real part shown, 1/s (default: 3 times the Kelvin–Voigt cutoff −1/(2η), or without
        Kelvin–Voigt damping 1.5 times the leftmost of the eight slowest design poles).

    Returns
    -------
    control.ControlPlot
        Lines (the branches), axes and figure, as python-control's plots return them.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    design = data.design_poles
    if left is None:
        slowest = design[np.argsort(np.abs(design))[:8]]
        left = 3.0 * data.cutoff if np.isfinite(data.cutoff) else 1.5 * min(slowest.real.min(), -1.0)
    left = float(left)
    xlim, ylim = _view(np.concatenate([data.poles, design]), left)
    lines = []
    for b in range(data.loci.shape[1]):
        branch = data.loci[:, b]
        lines += ax.plot(branch.real, branch.imag, "-", lw=1.0, color="tab:blue", alpha=0.8)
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
    legend = ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return _control_plot([lines], [ax], legend)


def airspeed_locus_plot(locus: AirspeedLocus, *, modes: int = 6) -> ControlPlot:
    """Eigenvalue branches against airspeed and the V-g-f view (damping ratio and frequency).

    Parameters
    ----------
    locus : AirspeedLocus
    modes : int
        Draw the relevant branches of at most this many distinct starting modes (lowest first).

    Returns
    -------
    control.ControlPlot
        Lines per axes (eigenvalues, damping, frequency), the three axes and the figure.
    """
    fig, (ax_z, ax_g, ax_f) = plt.subplots(1, 3, figsize=(16, 5))
    columns = np.flatnonzero(locus.relevant)
    columns = columns[np.argsort(np.abs(locus.values[0, columns]))][:modes]
    u = locus.airspeed
    lines: list[list] = [[], [], []]
    for b in columns:
        branch = locus.values[:, b]
        (line,) = ax_z.plot(branch.real, branch.imag, "-", lw=1.3, label=locus.labels[b])
        ax_z.plot(branch.real[0], branch.imag[0], "o", color=line.get_color(), ms=4)
        ax_z.plot(branch.real[-1], branch.imag[-1], ">", color=line.get_color(), ms=5)
        lines[0].append(line)
        lines[1] += ax_g.plot(u, damping_ratio(branch), "-", color=line.get_color(), label=locus.labels[b])
        lines[2] += ax_f.plot(u, branch.imag, "-", color=line.get_color(), label=locus.labels[b])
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
    if columns.size:
        legend = ax_g.legend(fontsize=8)
    else:  # every branch lies left of the Kelvin-Voigt cutoff: nothing resolved to draw
        legend = None
        ax_z.text(
            0.5, 0.5, "no branch right of the Kelvin–Voigt cutoff", transform=ax_z.transAxes, ha="center"
        )
    fig.tight_layout()
    return _control_plot(lines, [ax_z, ax_g, ax_f], legend)


_AXIS_LABELS = {
    "airspeed": "airspeed U (m/s)",
    "k1": "k1 (N·s/m)",
    "k2": "k2 (N·m·s/rad)",
    "eps1": "ε1 (1/s)",
    "eps2": "ε2 (1/s)",
}


def abscissa_map_plot(data: AbscissaMap, ax: plt.Axes | None = None) -> ControlPlot:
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
    return _control_plot([lines], [ax])


_LOAD_PANELS = (("root_bending_moment", "root bending moment (N·m)"), ("root_torque", "root torque (N·m)"))


def gust_history_plot(
    histories: list[GustHistory], ax: plt.Axes | None = None, *, labels=None
) -> ControlPlot:
    """The gust velocity and the root bending moment and torque against time, one line per history.

    Parameters
    ----------
    histories : list of GustHistory
    ax : matplotlib Axes, optional
        Three axes (gust, bending moment, torque); default a new figure.
    labels : list of str, optional
        Legend entry of each history (default: open or closed loop).
    """
    axes = list(ax) if ax is not None else list(plt.subplots(3, 1, figsize=(7, 7), sharex=True)[1])
    labels = labels or [("closed" if h.closed_loop else "open") + " loop" for h in histories]
    lines: list[list] = [[], [], []]
    for history, label in zip(histories, labels):
        frame = history.to_frame()
        lines[0] += axes[0].plot(frame.time, frame.gust_velocity, label=label)
        for axis, group, (column, _) in zip(axes[1:], lines[1:], _LOAD_PANELS):
            group += axis.plot(frame.time, frame[column], label=label)
    axes[0].set_ylabel("gust w_g (m/s)")
    for axis, (_, name) in zip(axes[1:], _LOAD_PANELS):
        axis.set_ylabel(name)
    axes[-1].set_xlabel("time (s)")
    for axis in axes:
        axis.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    return _control_plot(lines, axes)


def load_psd_plot(results: list[Turbulence], ax: plt.Axes | None = None, *, labels=None) -> ControlPlot:
    """PSD of the root bending moment and torque in turbulence (log-log), one line per result."""
    from .gusts import OUTPUT_COLUMNS

    axes = list(ax) if ax is not None else list(plt.subplots(1, 2, figsize=(10, 4), layout="constrained")[1])
    labels = labels or [("closed" if r.closed_loop else "open") + " loop" for r in results]
    lines: list[list] = [[], []]
    for result, label in zip(results, labels):
        hz = result.frequencies / (2 * np.pi)
        for axis, group, (column, name) in zip(axes, lines, _LOAD_PANELS):
            psd = result.psd[:, OUTPUT_COLUMNS.index(column)] * 2 * np.pi  # per Hz
            group += axis.loglog(hz, psd, label=label)
            axis.set(xlabel="frequency (Hz)", ylabel=f"PSD of {name} ² per Hz")
    for axis, group in zip(axes, lines):
        top = max(line.get_ydata().max() for line in group)
        axis.set_ylim(top * 1e-9, top * 10)
        axis.grid(True, which="both", alpha=0.3)
        axis.set_xlim(1e-3, 1e2)
    axes[0].legend(fontsize=8)
    return _control_plot(lines, axes)
