"""Interactive root-locus explorer: sliders for k1, k2, ε1, ε2 and airspeed over the live spectrum.

Works in any matplotlib window and in Jupyter with ipympl (``%matplotlib widget``). Drive it without a
screen by setting slider values (``explorer.sliders["k1"].set_val(...)``): every change recomputes.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.widgets import Button, Slider

from ..analysis.flutter import flutter_boundary
from ..analysis.locus import gain_locus
from ..analysis.spectrum import kelvin_voigt_cutoff, spectrum_of
from ..certify.paper import CertificateError, optimise
from ..model import DEFAULT_ORDER, Model
from ..parameters import SPEED_RANGE_FACTOR, Parameters, write_toml

__all__ = ["Explorer"]


class Explorer:
    """A figure with the closed-loop spectrum over the k1 root-locus branches and five sliders.

    Parameters
    ----------
    parameters : Parameters
    order : int
        Basis functions per field.
    save_to : path
        Parameter file written by the Save button (a TOML file every subcommand accepts).
    """

    def __init__(
        self, parameters: Parameters, order: int = DEFAULT_ORDER, save_to: str | Path = "explore.toml"
    ):
        self.model = Model.build(parameters, order)
        self.save_to = Path(save_to)
        ctrl, u_ref = parameters.controller, parameters.aero.U_ref
        scale = ctrl.scales()
        self.fig = plt.figure(figsize=(11, 8))
        self.ax = self.fig.add_axes([0.08, 0.38, 0.62, 0.57])
        self.info = self.fig.add_axes([0.73, 0.38, 0.25, 0.57])
        self.info.axis("off")
        specs = [
            ("k1", 0.0, 10 * scale.k1, ctrl.k1),
            ("k2", 0.0, 10 * scale.k2, ctrl.k2),
            ("eps1", 0.0, 10 * scale.eps1, ctrl.eps1),
            ("eps2", 0.0, 10 * scale.eps2, ctrl.eps2),
            ("airspeed", 0.0, 4 * u_ref, u_ref),
        ]
        self.sliders: dict[str, Slider] = {}
        for i, (name, lo, hi, value) in enumerate(specs):
            axis = self.fig.add_axes([0.12, 0.26 - 0.045 * i, 0.55, 0.03])
            self.sliders[name] = Slider(axis, name, lo, hi, valinit=value)
            self.sliders[name].on_changed(lambda _value: self.update())
        self.button = Button(self.fig.add_axes([0.75, 0.06, 0.2, 0.05]), "Save parameters")
        self.button.on_clicked(lambda _event: self.save())
        self.update()

    @property
    def parameters(self) -> Parameters:
        """The parameter set the sliders describe (gains and ε; the airspeed is `airspeed`)."""
        v = {name: float(s.val) for name, s in self.sliders.items() if name != "airspeed"}
        return self.model.parameters.replace(**v)

    @property
    def airspeed(self) -> float:
        """Slider airspeed, m/s."""
        return float(self.sliders["airspeed"].val)

    def state(self) -> dict[str, float]:
        """Current spectral abscissa, flutter speed and certified rate (NaN where none)."""
        return self._state

    def update(self) -> None:
        """Recompute and redraw for the current slider values."""
        p, u = self.parameters, self.airspeed
        model = self.model.with_controller(p.controller)
        spec = spectrum_of(model, u)
        self.eigenvalues = spec.eigenvalues
        locus = gain_locus(model, "k1", airspeed=u, points=30)
        flutter = flutter_boundary(model)
        try:
            rate = optimise(p, airspeed=u).rate
        except CertificateError:
            rate = math.nan
        self._state = {
            "spectral_abscissa": spec.spectral_abscissa,
            "flutter_speed": math.nan if flutter.speed is None else flutter.speed,
            "certified_rate": rate,
        }
        self._draw(locus, kelvin_voigt_cutoff(p))

    def _draw(self, locus, cutoff: float) -> None:
        ax = self.ax
        ax.clear()
        for b in range(locus.loci.shape[1]):
            ax.plot(locus.loci[:, b].real, locus.loci[:, b].imag, "-", color="0.75", lw=0.8)
        self.points = ax.scatter(
            self.eigenvalues.real,
            self.eigenvalues.imag,
            c="tab:red",
            s=25,
            zorder=3,
            label="closed-loop eigenvalues",
        )
        shown = self.eigenvalues[self.eigenvalues.real > (3 * cutoff if np.isfinite(cutoff) else -np.inf)]
        right = shown if shown.size else self.eigenvalues
        ax.set_xlim(
            min(right.real.min() * 1.2, -1.0), max(0.2 * abs(right.real.min()), right.real.max() * 1.2)
        )
        ax.set_ylim(-1.2 * np.abs(right.imag).max() - 1, 1.2 * np.abs(right.imag).max() + 1)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set(
            xlabel="Re λ (1/s)",
            ylabel="Im λ (1/s)",
            title="Closed-loop spectrum over the k1 root locus (grey)",
        )
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
        st = self._state
        flutter = (
            f"none up to {SPEED_RANGE_FACTOR:g} U_ref"
            if math.isnan(st["flutter_speed"])
            else f"{st['flutter_speed']:.5g} m/s"
        )
        rate = "not certified" if math.isnan(st["certified_rate"]) else f"{st['certified_rate']:.3g} 1/s"
        text = (
            f"spectral abscissa\n  {st['spectral_abscissa']:.5g} 1/s\n\nflutter speed\n  {flutter}\n\n"
            f"certified rate Λ\n  {rate}\n\nair: {self.sliders['airspeed'].val:.4g} m/s"
        )
        self.info.clear()
        self.info.axis("off")
        self.info.text(0.0, 1.0, text, va="top", family="monospace", fontsize=10)
        self.fig.canvas.draw_idle()

    def saved_parameters(self) -> Parameters:
        """The slider state as a parameter set whose reference airspeed is the slider's airspeed.

        Quasi-steady scaling is exact, so the aerodynamic coefficients are rescaled to that airspeed
        and every subcommand run on the file at its default airspeed sees the explorer's model.
        At airspeed 0 the reference airspeed is kept (and the file describes U = U_ref).
        """
        p = self.parameters
        if self.airspeed == 0:
            return p
        scaled = p.aero.scaled(p.speed_ratio(self.airspeed))
        return p.replace(**{f.name: getattr(scaled, f.name) for f in dataclasses.fields(scaled)})

    def save(self, path: str | Path | None = None) -> Path:
        """Write `saved_parameters` as a TOML file (atomically); returns its path."""
        path = Path(path or self.save_to)
        write_toml(dataclasses.replace(self.saved_parameters(), name="aeroflex explore"), path)
        return path
