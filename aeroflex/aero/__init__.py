"""Aerodynamic models: strip theory with its quasi-steady and Theodorsen (rational-lag) forms."""
