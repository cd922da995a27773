"""Shared fixtures of the test suite: the presets, and figures closed after every test."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from aeroflex import preset  # noqa: E402


@pytest.fixture(scope="session")
def paper():
    return preset("paper")


@pytest.fixture(scope="session")
def goland():
    return preset("goland")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")
