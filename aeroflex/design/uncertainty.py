"""Parameter uncertainty: distributions about the nominal values, from a parameter file's ``[uncertainty]``
table, and randomized quasi-Monte Carlo samples of them (docs/synthesis.md).

Per parameter ``normal`` (``std``) or ``uniform`` (``half_width``, or ``low`` and ``high``), each an
absolute value or a percentage of the nominal (``"10%"``). The samples are R independently scrambled
Sobol' sequences (`scipy.stats.qmc`) mapped to the distributions.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.stats

from ..core.limits import MAX_QMC_SAMPLES, MAX_REPLICATES, check_integer
from ..parameters import NAMES, ParameterError, Parameters, uncertainty_table

__all__ = [
    "DISTRIBUTIONS",
    "DEFAULT_UNCERTAINTY",
    "Uncertain",
    "uncertainty_from",
    "load_uncertainty",
    "qmc_samples",
]


DISTRIBUTIONS = ("normal", "uniform")


DEFAULT_UNCERTAINTY = {
    "EI": {"distribution": "uniform", "half_width": "10%"},
    "GJ": {"distribution": "uniform", "half_width": "10%"},
    "x_c": {"distribution": "uniform", "half_width": "10%"},
}
"""EI, GJ and the mass offset each off by up to ten percent."""


TEXT = {"aerodynamics", "lags", "basis", "masses", "flaps"}


@dataclass(frozen=True)
class Uncertain:
    """One uncertain parameter: ``nominal + scale · ξ`` with ξ standard normal, or uniform on [−1, 1].

    Attributes
    ----------
    name : str
    distribution : {"normal", "uniform"}
    nominal, scale : float
        SI; scale is the standard deviation or the half-width.
    """

    name: str
    distribution: str
    nominal: float
    scale: float

    @property
    def box(self) -> tuple[float, float]:
        """The box of the worst-case search: the uniform's support, or ±2σ."""
        width = self.scale if self.distribution == "uniform" else 2 * self.scale
        return self.nominal - width, self.nominal + width

    def values(self, u: np.ndarray) -> np.ndarray:
        """Values at uniform variates u in (0, 1)."""
        if self.distribution == "uniform":
            return self.nominal + self.scale * (2 * u - 1)
        return self.nominal + self.scale * scipy.stats.norm.ppf(u)


def _amount(name: str, key: str, text, nominal: float) -> float:
    """An absolute value or ``"N%"`` of the nominal."""
    if isinstance(text, str) and text.strip().endswith("%"):
        try:
            share = float(text.strip()[:-1]) / 100
        except ValueError:
            raise ParameterError(f"uncertainty {name}.{key} = {text!r}: expected a number or 'N%'") from None
        value = share * abs(nominal)
    elif isinstance(text, (int, float)) and not isinstance(text, bool):
        value = float(text)
    else:
        raise ParameterError(f"uncertainty {name}.{key} = {text!r}: expected a number or 'N%'")
    if not math.isfinite(value):
        raise ParameterError(f"uncertainty {name}.{key} = {text!r}: must be finite")
    return value


def uncertainty_from(table: Mapping, parameters: Parameters) -> tuple[Uncertain, ...]:
    """The uncertain parameters of an ``[uncertainty]`` table (name → ``{distribution, std |
    half_width | low, high}``) about the nominal `parameters`."""
    out = []
    for name, spec in table.items():
        if name not in NAMES or name in TEXT:
            raise ParameterError(f"uncertainty {name!r}: not a numeric parameter; known: {', '.join(NAMES)}")
        if not isinstance(spec, Mapping):
            raise ParameterError(
                f"uncertainty {name} = {spec!r}: expected a table {{distribution = ..., ...}}"
            )
        kind = spec.get("distribution")
        if kind not in DISTRIBUTIONS:
            raise ParameterError(
                f"uncertainty {name}.distribution = {kind!r}: must be one of {', '.join(DISTRIBUTIONS)}"
            )
        nominal = parameters.number(name)  # a table's: the factor 1 on all of it
        if kind == "normal":
            scale = _amount(name, "std", spec.get("std"), nominal)
        elif kind == "uniform" and "half_width" in spec:
            scale = _amount(name, "half_width", spec["half_width"], nominal)
        elif kind == "uniform" and {"low", "high"} <= set(spec):
            low, high = (_amount(name, k, spec[k], nominal) for k in ("low", "high"))
            if not low < high:
                raise ParameterError(f"uncertainty {name}: need low < high, got {low:g} and {high:g}")
            nominal, scale = 0.5 * (low + high), 0.5 * (high - low)
        else:
            raise ParameterError(
                f"uncertainty {name} = {dict(spec)!r}: give distribution = 'normal' with std, or 'uniform' with "
                "half_width or low and high"
            )
        unknown = set(spec) - {"distribution", "std", "half_width", "low", "high"}
        if unknown:
            raise ParameterError(f"uncertainty {name}: unknown keys {sorted(unknown)}")
        if not scale > 0:
            raise ParameterError(f"uncertainty {name}: the spread must be > 0, got {scale:g}")
        ends = (nominal - scale, nominal + scale) if kind == "uniform" else (nominal,)
        for end in ends:  # the box (the normal's centre) must hold admissible values of the parameter
            try:
                parameters.replace_numbers(**{name: end})
            except ParameterError as exc:
                raise ParameterError(
                    f"uncertainty {name}: {'its box' if kind == 'uniform' else 'its mean'} leaves the admissible values ({exc})"
                ) from None
        out.append(Uncertain(name, kind, nominal, scale))
    if not out:
        raise ParameterError("uncertainty: the table names no parameter")
    return tuple(out)


def qmc_samples(uncertain: tuple[Uncertain, ...], samples: int, replicates: int, seed: int = 0) -> np.ndarray:
    """Parameter values (R, M, d): R scrambled Sobol' replicates of M = samples / R points each."""
    replicates = check_integer("replicates", replicates, 2, MAX_REPLICATES, " (the interval is over them)")
    samples = check_integer(
        "samples", samples, 2 * replicates, MAX_QMC_SAMPLES, " (at least 2 per replicate)"
    )
    seed = check_integer("seed", seed, 0)
    per = samples // replicates
    rng = np.random.default_rng(seed)
    out = np.empty((replicates, per, len(uncertain)))
    for k in range(replicates):
        sobol = scipy.stats.qmc.Sobol(len(uncertain), scramble=True, seed=rng)
        with warnings.catch_warnings():  # counts other than powers of two: still unbiased, less balanced
            warnings.simplefilter("ignore", UserWarning)
            u = np.clip(sobol.random(per), 1e-12, 1 - 1e-12)
        out[k] = np.stack([p.values(u[:, j]) for j, p in enumerate(uncertain)], axis=1)
    return out


def load_uncertainty(parameters: Parameters, path: str | None = None) -> tuple[Uncertain, ...]:
    """The uncertain parameters of the ``[uncertainty]`` table of the parameter file `path`, or
    `DEFAULT_UNCERTAINTY` (without a file, or a file without the table), about `parameters`."""
    table = uncertainty_table(path) if path is not None else None
    return uncertainty_from(DEFAULT_UNCERTAINTY if table is None else table, parameters)
