"""Aerodynamic models: Theodorsen's function and its rational lags (`theodorsen`), and the strip loads
in the Galerkin coefficients (`strip`)."""
