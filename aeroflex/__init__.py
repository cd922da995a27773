"""aeroflex: Galerkin reduction and control analysis of a flexible wing with a tip store.

The model is the coupled bending–torsion wing of Lhachemi, Saussié & Zhu under unsteady aerodynamic
loads with two PD tip controllers, reduced on an integrated-Legendre basis to a state space model.
"""

__version__ = "0.1.0"

from .model import DEFAULT_ORDER, Model
from .parameters import Aerodynamics, Controller, ParameterError, Parameters, Wing, load_toml, preset
from .spectrum import Spectrum, converged_order, convergence_table, sort_eigenvalues, spectrum

__all__ = [
    "__version__",
    "DEFAULT_ORDER",
    "Model",
    "Aerodynamics",
    "Controller",
    "ParameterError",
    "Parameters",
    "Wing",
    "load_toml",
    "preset",
    "Spectrum",
    "convergence_table",
    "converged_order",
    "sort_eigenvalues",
    "spectrum",
]
