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

from .certificate import CertificateError, optimise
from .flutter import flutter_boundary
from .locus import gain_locus
from .model import DEFAULT_ORDER, Model
from .parameters import Parameters, write_toml
from .spectrum import kelvin_voigt_cutoff, spectrum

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
        c, u_ref = parameters.controller, parameters.aero.U_ref
        self.fig = plt.figure(figsize=(11, 8))
        self.ax = self.fig.add_axes([0.08, 0.38, 0.62, 0.57])
        self.info = self.fig.add_axes([0.73, 0.38, 0.25, 0.57])
        self.info.axis("off")
        specs = [
            ("k1", 0.0, 10 * (c.k1 or 5000.0), c.k1),
            ("k2", 0.0, 10 * (c.k2 or 2500.0), c.k2),
            ("eps1", 0.0, 10 * (c.eps1 or 1e-3), c.eps1),
            ("eps2", 0.0, 10 * (c.eps2 or 1e-3), c.eps2),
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
        """The parameter set the sliders describe (gains and ε; the airspeed is `speed_ratio`)."""
        v = {name: float(s.val) for name, s in self.sliders.items() if name != "airspeed"}
        return self.model.parameters.replace(**v)

    @property
    def speed_ratio(self) -> float:
        """Slider airspeed over U_ref."""
        return float(self.sliders["airspeed"].val) / self.model.parameters.aero.U_ref

    def state(self) -> dict[str, float]:
        """Current spectral abscissa, flutter speed and certified rate (NaN where none)."""
        return self._state

    def update(self) -> None:
        """Recompute and redraw for the current slider values."""
        p, s = self.parameters, self.speed_ratio
        model = self.model.with_controller(p.controller)
        spec = spectrum(model, s)
        self.eigenvalues = spec.eigenvalues
        locus = gain_locus(model, "k1", speed_ratio=s, points=30)
        flutter = flutter_boundary(model, (0.0, 30 * p.aero.U_ref))
        try:
            rate = optimise(p, speed_ratio=s, restarts=1).rate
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
            "none up to 30 U_ref" if math.isnan(st["flutter_speed"]) else f"{st['flutter_speed']:.5g} m/s"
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
        p, s = self.parameters, self.speed_ratio
        if s == 0:
            return p
        a = p.aero
        return p.replace(
            alpha_w=a.alpha_w * s**2,
            alpha_phi=a.alpha_phi * s**2,
            beta_w=a.beta_w * s,
            gamma_w=a.gamma_w * s,
            beta_phi=a.beta_phi * s,
            gamma_phi=a.gamma_phi * s,
            U_ref=a.U_ref * s,
        )

    def save(self, path: str | Path | None = None) -> Path:
        """Write `saved_parameters` as a TOML file (atomically); returns its path."""
        path = Path(path or self.save_to)
        write_toml(dataclasses.replace(self.saved_parameters(), name="aeroflex explore"), path)
        return path
