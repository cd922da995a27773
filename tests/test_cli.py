"""The command line contract of ``aeroflex spectrum``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from helpers import CERTIFY_KEYS, run, strict

from aeroflex import Model, spectrum_of
from aeroflex.cli import main
from aeroflex.parameters import NAMES


def run_json(capsys, *args):
    assert main(["spectrum", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_spectrum_json_keys_and_values(capsys, paper):
    out = run_json(capsys)
    assert set(out) == {
        "eigenvalues",
        "spectral_abscissa",
        "order",
        "airspeed",
        "closed_loop",
        "lags",
        "parameters",
        "assumed",
    }
    assert out["order"] == 8 and out["airspeed"] == 240.0 and out["closed_loop"] is True
    assert out["lags"] == 0  # the coefficient law has no lag states
    assert list(out["parameters"]) == list(NAMES)
    assert set(out["assumed"]) == set(paper.assumed)
    assert len(out["eigenvalues"]) == 10
    expected = spectrum_of(Model.build(paper, 8)).eigenvalues[:10]
    got = np.array([e["real"] + 1j * e["imag"] for e in out["eigenvalues"]])
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    assert out["spectral_abscissa"] == pytest.approx(expected[0].real, rel=1e-12)


def test_spectrum_json_ordering_of_an_undamped_model(capsys):
    out = run_json(
        capsys, "--preset", "goland", "--set", "aerodynamics=quasi-steady", "--airspeed", "0", "--count", "6"
    )
    ev = out["eigenvalues"]
    imag = [e["imag"] for e in ev]
    assert imag[0] > 0 and imag[1] == -imag[0]  # conjugates adjacent, positive first
    assert 0 < imag[0] < imag[2] < imag[4]  # lowest modes first
    assert out["closed_loop"] is False and out["airspeed"] == 0.0  # no gains: the open loop, said so


def test_spectrum_options(capsys, paper):
    out = run_json(
        capsys,
        "--open-loop",
        "--speed-ratio",
        "0.5",
        "--order",
        "6",
        "--count",
        "3",
        "--set",
        "k1=100",
        "--set",
        "EI=3e8",
    )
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
        (["--order", "0"], "--order = 0: must be an integer from 1 to 64"),
        (["--count", "x"], "--count = 'x'"),
        (["--airspeed", "-3"], "--airspeed = -3: must be a finite number >= 0"),
        (["--airspeed", "3", "--speed-ratio", "1"], "not allowed with"),
        (["--params", "/nonexistent.toml"], "No such file"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, args, message):
    assert main(["spectrum", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_module_entry_point_exit_status():
    result = subprocess.run(
        [sys.executable, "-m", "aeroflex", "spectrum", "--set", "rho=0"], capture_output=True, text=True
    )
    assert result.returncode == 2
    assert result.stderr.strip() == "aeroflex spectrum: error: parameter rho = 0.0: must be > 0"
    assert result.stdout == ""


def test_locus_writes_figure_and_csv(tmp_path, capsys):
    png, csv = tmp_path / "k1.png", tmp_path / "k1.csv"
    assert main(["locus", "--vary", "k1", "--order", "4", "--out", str(png), "--csv", str(csv)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert csv.read_text().splitlines()[0] == "gain,branch,real,imag"
    air = tmp_path / "air.png"
    assert (
        main(
            [
                "locus",
                "--vary",
                "airspeed",
                "--range",
                "0:500",
                "--order",
                "4",
                "--out",
                str(air),
                "--csv",
                str(tmp_path / "air.csv"),
            ]
        )
        == 0
    )
    assert air.stat().st_size > 0
    assert (
        (tmp_path / "air.csv")
        .read_text()
        .startswith("airspeed,branch,mode,real,imag,frequency,frequency_hz,damping_ratio")
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["air.csv", "air.png", "k1.csv", "k1.png"]


def test_flutter_json_contract(capsys, goland):
    args = [
        "flutter",
        "--preset",
        "goland",
        "--set",
        "aerodynamics=quasi-steady",
        "--set",
        "x_c=0.18288",
        "--open-loop",
    ]
    assert main([*args, "--speed-range", "0:400", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"speed", "speed_ratio", "kind", "frequency", "mode", "closed_loop"} <= set(out)
    assert out["kind"] == "divergence" and out["closed_loop"] is False and out["method"] == "state-space"
    assert out["speed_ratio"] == pytest.approx(out["speed"] / goland.aero.U_ref)
    assert main(["flutter", "--speed-range", "0:500", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speed"] is None and out["status"] == "no crossing in range"


def test_flutter_gain_grid_csv(tmp_path, capsys):
    path = tmp_path / "grid.csv"
    assert (
        main(
            [
                "flutter",
                "--order",
                "4",
                "--k1-grid",
                "0:5000:2",
                "--k2-grid",
                "0:2500:2",
                "--speed-range",
                "0:7200",
                "--csv",
                str(path),
                "--quiet",
            ]
        )
        == 0
    )
    assert path.read_text().splitlines()[0] == "k1,k2,speed,kind,frequency,mode,status"


def test_margins_csv_and_markdown(tmp_path, capsys):
    path = tmp_path / "m.csv"
    assert (
        main(["margins", "--speeds", "0:240:2", "--order", "4", "--csv", str(path), "--markdown", "--quiet"])
        == 0
    )
    header = path.read_text().splitlines()[0].split(",")
    assert header[:14] == [
        "airspeed",
        "speed_ratio",
        "spectral_abscissa",
        "min_damping_ratio",
        "L_gain_margin",
        "L_phase_margin_deg",
        "L_wcg",
        "L_wcp",
        "M_gain_margin",
        "M_phase_margin_deg",
        "M_wcg",
        "M_wcp",
        "disk_margin",
        "stable",
    ]
    first_line = capsys.readouterr().out.splitlines()[0]
    assert first_line.startswith("|") and "airspeed" in first_line and "disk_margin" in first_line


@pytest.mark.parametrize(
    "args, message",
    [
        (["flutter", "--speed-range", "5:1"], "--speed-range = '5:1': need 0 <= A < B"),
        (["flutter", "--speed-range", "a:b"], "expected A:B with numbers"),
        (["flutter", "--k1-grid", "0:1:3"], "--k1-grid and --k2-grid go together"),
        (["margins"], "one of the arguments --speeds --speed-ratios is required"),
        (["margins", "--speeds", "0:10:1"], "need N >= 2 points"),
        (["locus", "--vary", "k3", "--out", "x.png"], "invalid choice: 'k3'"),
        (["locus", "--vary", "k1"], "the following arguments are required: --out"),
        (["locus", "--vary", "k1", "--range=-1:3", "--out", "x.png"], "need 0 <= A < B"),
        (
            ["locus", "--vary", "k1", "--open-loop", "--out", "x.png"],
            "--open-loop applies to --vary airspeed only",
        ),
    ],
)
def test_analysis_bad_input(capsys, args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_certify_json_contract(capsys, paper):
    assert main(["certify", "--json", "--order", "6", "--speed-range", "0:2000"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= CERTIFY_KEYS
    assert out["assumption_holds"] is True and out["failed"] == [] and out["absolute_values_used"] is True
    assert out["eps1"] == paper.controller.eps1 and set(out["lambdas"]) == {f"lambda{i}" for i in range(1, 7)}
    assert out["conservatism"] == pytest.approx(out["spectral_energy_rate"] / out["rate"])
    assert 0 < out["rate"] < out["spectral_energy_rate"]
    assert out["certified_speed"] > 240.0 and out["flutter_speed"] is None


def test_certify_refuses_without_store(capsys):
    assert main(["certify", "--preset", "goland"]) == 2
    assert "for its coefficient law" in capsys.readouterr().err
    assert main(["certify", "--preset", "goland", "--set", "aerodynamics=quasi-steady"]) == 2
    assert "the paper's certificate needs m_s > 0" in capsys.readouterr().err
    assert main(["certify", "--eps1", "0.001"]) == 2
    assert "--eps1 = 0.001, --eps2 = None: give both or neither" in capsys.readouterr().err


def test_report_command_writes_one_study(tmp_path, capsys):
    out = tmp_path / "r"
    assert (
        main(["report", "--only", "spectrum", "--quick", "--order", "4", "--out", str(out), "--quiet"]) == 0
    )
    assert (out / "index.md").exists() and (out / "spectrum.md").exists()
    assert main(["report", "--only", "nothing", "--out", str(out)]) == 2
    assert "invalid choice: 'nothing'" in capsys.readouterr().err


def test_studies_module_help_and_errors(capsys):
    from aeroflex.studies.__main__ import run

    assert run(["--help"]) == 0 and "spectrum" in capsys.readouterr().out
    assert run(["bogus"]) == 2 and len(capsys.readouterr().err.strip().splitlines()) == 1


def test_zero_gains_are_the_open_loop_said_so_and_quiet_is_everywhere(capsys):
    status, out, err = run(
        capsys, "spectrum", "--preset", "goland", "--order", "4", "--count", "1", "--quiet"
    )
    assert status == 0 and "open loop (no control law: k1 = k2 = 0)" in out
    status, out, err = run(capsys, "spectrum", "--preset", "goland", "--order", "4", "--json")
    assert strict(out)["closed_loop"] is False
    for command in (
        ["gust", "--preset", "goland", "--profile", "1-cos"],
        ["reversal", "--preset", "goland", "--flap", "a:4.5:6.096:0.25"],
        ["design", "--method", "pd"],
    ):
        status, out, err = run(capsys, *command, "--order", "4", "--quiet")
        assert status == 0, (command, err)


def test_the_locus_frequency_is_the_damped_one_as_p_ks(tmp_path, capsys):
    import pandas as pd

    csv = tmp_path / "air.csv"
    status, out, err = run(
        capsys, "locus", "--preset", "goland", "--order", "4", "--vary", "airspeed", "--range", "0:200",
        "--open-loop", "--out", str(tmp_path / "air.png"), "--csv", str(csv), "--quiet",
    )  # fmt: skip
    assert status == 0, err
    table = pd.read_csv(csv)
    np.testing.assert_allclose(table["frequency"], table["imag"].abs(), rtol=1e-12)
    np.testing.assert_allclose(table["frequency_hz"], table["frequency"] / (2 * np.pi), rtol=1e-12)


def test_an_unknown_option_is_named_by_its_subcommand(capsys):
    status, out, err = run(capsys, "gust", "--bogus")
    assert status == 2 and err.startswith("aeroflex gust: error: unrecognized arguments: --bogus")


def test_an_interrupt_after_the_outputs_are_written_says_so(tmp_path, capsys, monkeypatch):
    """Ctrl-C (or SIGTERM) once the files are renamed into place: the message names them, it does not say
    that nothing changed."""
    from aeroflex.cli import spectrum as spectrum_command
    from aeroflex.core.io import write_text

    target = tmp_path / "out.csv"

    def interrupted(args):
        write_text(target, "new")
        raise KeyboardInterrupt

    monkeypatch.setattr(spectrum_command, "run", interrupted)
    status, out, err = run(capsys, "spectrum")
    assert status == 130 and f"interrupted; its output files were already written ({target})" in err
    monkeypatch.setattr(spectrum_command, "run", lambda args: (_ for _ in ()).throw(KeyboardInterrupt))
    status, out, err = run(capsys, "spectrum")
    assert status == 130 and "interrupted; no output file was changed" in err


def test_a_too_fine_time_step_names_the_step(capsys):
    status, out, err = run(capsys, "gust", "--preset", "goland", "--profile", "step", "--time-step", "1e-6")
    assert status == 2 and "--time-step = 1e-06 s over a duration of" in err and "(the default)" in err


def test_flutter_keeps_the_modes_it_is_told(capsys):
    """``--modes M``: a modal reduction of the Galerkin model; all of them is the model itself, six of
    Goland's sixteen move p-k's flutter by 2.5e-6."""
    base = ["flutter", "--preset", "goland", "--method", "pk", "--speed-range", "0:300", "--json", "--quiet"]
    full = strict(run(capsys, *base)[1])["speed"]
    assert strict(run(capsys, *base, "--modes", "16")[1])["speed"] == pytest.approx(full, rel=1e-10)
    assert strict(run(capsys, *base, "--modes", "6")[1])["speed"] == pytest.approx(full, rel=1e-5)
    status, out, err = run(capsys, *base, "--modes", "40")
    assert status == 2 and "--modes = 40: must be an integer from 1 to 16 (2 x order)" in err
