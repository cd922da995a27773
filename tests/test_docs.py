"""The API reference: Sphinx with numpydoc builds it from the docstrings with warnings as errors."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_the_api_reference_builds_without_a_warning(tmp_path):
    source = tmp_path / "api"
    shutil.copytree(ROOT / "docs" / "api", source, ignore=shutil.ignore_patterns("generated"))
    out = tmp_path / "html"
    run = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(source), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    pages = {p.name for p in (out / "generated").glob("*.html")}
    for room in ("core", "analysis", "loads", "design", "certify", "structure", "aero", "plotting"):
        assert f"aeroflex.{room}.html" in pages, room
    text = (out / "generated" / "aeroflex.analysis.pk.html").read_text()
    assert "pk_flutter" in text and "PkResult" in text and "speed_range" in text
