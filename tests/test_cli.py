"""The command line contract of ``aeroflex spectrum``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from aeroflex import Model, spectrum
from aeroflex.cli import main
from aeroflex.parameters import NAMES


def run_json(capsys, *args):
    assert main(["spectrum", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_spectrum_json_keys_and_values(capsys, paper):
    out = run_json(capsys)
    assert set(out) == {"eigenvalues", "spectral_abscissa", "order", "airspeed", "closed_loop",
                        "parameters", "assumed"}  # fmt: skip
    assert out["order"] == 8 and out["airspeed"] == 240.0 and out["closed_loop"] is True
    assert list(out["parameters"]) == list(NAMES)
    assert set(out["assumed"]) == set(paper.assumed)
    assert len(out["eigenvalues"]) == 10
    expected = spectrum(Model.build(paper, 8)).eigenvalues[:10]
    got = np.array([e["real"] + 1j * e["imag"] for e in out["eigenvalues"]])
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    assert out["spectral_abscissa"] == pytest.approx(expected[0].real, rel=1e-12)


def test_spectrum_json_ordering_of_an_undamped_model(capsys):
    out = run_json(capsys, "--preset", "goland", "--airspeed", "0", "--count", "6")
    ev = out["eigenvalues"]
    imag = [e["imag"] for e in ev]
    assert imag[0] > 0 and imag[1] == -imag[0]  # conjugates adjacent, positive first
    assert 0 < imag[0] < imag[2] < imag[4]  # lowest modes first
    assert out["closed_loop"] is True and out["airspeed"] == 0.0


def test_spectrum_options(capsys, paper):
    out = run_json(capsys, "--open-loop", "--speed-ratio", "0.5", "--order", "6", "--count", "3",
                   "--set", "k1=100", "--set", "EI=3e8")  # fmt: skip
    assert out["closed_loop"] is False and out["order"] == 6 and len(out["eigenvalues"]) == 3
    assert out["airspeed"] == 120.0
    assert out["parameters"]["k1"] == 100.0 and "EI" not in out["assumed"]


def test_spectrum_params_file(capsys, tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('preset = "goland"\nk1 = 10.0\n')
    out = run_json(capsys, "--params", str(path), "--airspeed", "50")
    assert out["parameters"]["k1"] == 10.0 and out["parameters"]["l"] == 6.096


def test_spectrum_table_shows_provenance(capsys):
    assert main(["spectrum"]) == 0
    text = capsys.readouterr().out
    assert "damping ratio" in text and "frequency (rad/s)" in text
    assert "Assumed values" in text and "accumulation" in text


@pytest.mark.parametrize(
    "args, message",
    [
        (["--set", "EJ=1"], "unknown parameter 'EJ'"),
        (["--set", "EI"], "expected NAME=VALUE"),
        (["--set", "EI=big"], "is not a number"),
        (["--set", "EI=-1"], "parameter EI = -1.0: must be > 0"),
        (["--preset", "nope"], "unknown preset 'nope'"),
        (["--order", "0"], "--order = 0: must be an integer >= 1"),
        (["--count", "x"], "--count = 'x'"),
        (["--airspeed", "-3"], "--airspeed = -3.0"),
        (["--airspeed", "3", "--speed-ratio", "1"], "not allowed with"),
        (["--params", "/nonexistent.toml"], "No such file"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, args, message):
    assert main(["spectrum", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_module_entry_point_exit_status():
    result = subprocess.run([sys.executable, "-m", "aeroflex", "spectrum", "--set", "rho=0"],
                            capture_output=True, text=True)  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.strip() == "aeroflex spectrum: error: parameter rho = 0.0: must be > 0"
    assert result.stdout == ""
