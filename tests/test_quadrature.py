"""The adaptive Gauss–Kronrod quadrature against exact integrals: its rules' polynomial degrees, a
resonance much narrower than its first intervals, slow tails, and divergent columns."""

from __future__ import annotations

import numpy as np
import pytest

from aeroflex.core.errors import NumericalError
from aeroflex.core.quadrature import gauss_kronrod, integrate_half_line


def test_the_rules_are_exact_to_their_degrees():
    x, kronrod, gauss = gauss_kronrod()
    for degree in range(24):
        exact = (1 - (-1) ** (degree + 1)) / (degree + 1)
        assert abs(kronrod @ x**degree - exact) < 1e-14 or degree > 22
        assert abs(gauss @ x**degree - exact) < 1e-14 or degree > 13
    assert abs(gauss @ x**14 - 2 / 15) > 1e-6  # the Gauss rule is not exact beyond its degree


def test_half_line_integrals_against_closed_forms():
    width = 1e-4

    def f(w):
        assert np.all(np.diff(w) > 0)  # the integrand sees ascending points
        lorentz = width / np.pi / ((w - 100) ** 2 + width**2)
        return np.stack(
            [lorentz, np.exp(-w), 1 / (1 + w**2), w ** (-5 / 3) / (1 + w ** (-5 / 3)), 1 / (1 + w)], 1
        )

    got = integrate_half_line(f, [100.0, 200.0], rtol=1e-9)
    lorentz = 0.5 + np.arctan(100 / width) / np.pi
    reference = [lorentz, 1.0, np.pi / 2]
    np.testing.assert_allclose(got[:3], reference, rtol=1e-8)
    # ∫₀^∞ 1/(1 + w^(5/3)) dw = (π/(5/3)) / sin(π/(5/3))
    assert got[3] == pytest.approx((np.pi * 3 / 5) / np.sin(np.pi * 3 / 5), rel=1e-6)
    assert np.isinf(got[4])


def test_it_says_when_it_cannot_reach_the_accuracy():
    with pytest.raises(NumericalError, match="did not reach"):
        integrate_half_line(
            lambda w: np.sin(1e6 * w)[:, None] ** 2 * np.exp(-w)[:, None],
            [1.0],
            rtol=1e-12,
            max_intervals=200,
        )
