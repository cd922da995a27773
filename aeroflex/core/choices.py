"""The words the library's options accept, kept in the bottom layer so that the command line can build
its parser from them without loading the analyses (which load matplotlib). Each analysis module
re-exports its own under the name it uses."""

from __future__ import annotations

__all__ = ["FLUTTER_METHODS", "GAIN_VARIABLES", "SYNTHESIS_METHODS", "GUST_PROFILES", "TURBULENCE_SPECTRA"]

FLUTTER_METHODS = ("state-space", "pk", "k")
"""`aeroflex.analysis.flutter.flutter_analysis`: eigenvalues of the state-space model with its lag
states, and the frequency-domain p-k and k methods with the exact Theodorsen function."""

GAIN_VARIABLES = ("k1", "k2", "ray")
"""`aeroflex.analysis.locus.gain_locus`: one PD gain (the other loop closed), or both along the ray
κ (k1, k2) of the design."""

SYNTHESIS_METHODS = ("pd", "lqr", "lqg", "hinf")
"""`aeroflex.design.synthesis.design`: the paper's PD law, LQR, LQG and H∞."""

GUST_PROFILES = ("step", "1-cos", "tuned", "turbulence")
"""`aeroflex.loads.profiles.gust_response`: the sharp-edged gust, one 1-cosine gust, the tuned
1-cosine search over gradients (CS-25.341(a)) and continuous turbulence (CS-25.341(b))."""

TURBULENCE_SPECTRA = ("von-karman", "dryden")
"""`aeroflex.loads.turbulence.turbulence`: the von Kármán spectrum of CS-25.341(b) and Dryden's rational
one."""
