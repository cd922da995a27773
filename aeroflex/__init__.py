"""aeroflex: Galerkin reduction and control analysis of a flexible wing with a tip store.

The model is the coupled bending–torsion wing of Lhachemi, Saussié & Zhu under unsteady aerodynamic
loads with two PD tip controllers, reduced on an integrated-Legendre basis to a state space model; its
sections may vary along the span (`Section`) and carry masses (`PointMass`).
The names below are loaded on first use, so that ``import aeroflex.cli`` stays light (the command
line checks its environment before numpy, python-control or matplotlib are imported).
"""

from __future__ import annotations

import importlib

__version__ = "0.2.0"

_EXPORTS = {
    "DEFAULT_ORDER": "structure.basis",
    "MAX_ORDER": "structure.basis",
    "Model": "model",
    "Aerodynamics": "parameters",
    "Controller": "parameters",
    "Parameters": "parameters",
    "Wing": "parameters",
    "load_toml": "parameters",
    "preset": "parameters",
    "Section": "spanwise",
    "PointMass": "spanwise",
    "ParameterError": "core.errors",
    "NumericalError": "core.errors",
    "Spectrum": "analysis.spectrum",
    "convergence_table": "analysis.spectrum",
    "converged_order": "analysis.spectrum",
    "sort_eigenvalues": "analysis.spectrum",
    "spectrum_of": "analysis.spectrum",
    "flutter_analysis": "analysis.flutter",
    "pk_flutter": "analysis.pk",
    "k_flutter": "analysis.pk",
    "airspeed_locus": "analysis.locus",
    "gain_locus": "analysis.locus",
    "sol145": "nastran.sol145",
    "margins_table": "analysis.margins",
    "design": "design.synthesis",
    "certify": "certify.comparison",
    "ModalModel": "modal",
    "load_modal": "modal",
    "ModalStructure": "structure.modal",
    "TabulatedForces": "aero.tabulated",
    "gust_plant": "loads.plant",
    "gust_loop": "loads.plant",
    "gust_history": "loads.discrete",
    "tuned_gust": "loads.discrete",
    "turbulence": "loads.turbulence",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'aeroflex' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
