"""The command-line contract under hostile input: one line and exit 2 for bad input, exit 0 for good,
strict JSON, no traceback, and no existing file touched by a failed run."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import CERTIFY_KEYS, run, strict
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aeroflex import Model, preset, sort_eigenvalues, spectrum_of
from aeroflex.cli import STUDY_NAMES, main
from aeroflex.parameters import NAMES
from aeroflex.studies import STUDIES

REFERENCE = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()


def assert_contract(status, err):
    assert status in (0, 2), err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) <= (1 if status == 2 else 3), err


def test_cli_names_every_study():
    assert tuple(STUDIES) == STUDY_NAMES


# --- values from 1e-300 to 1e308 ------------------------------------------------------------------

magnitudes = st.sampled_from([1e-300, 1e-30, 1e-6, 1e-3, 0.5, 1.0, 3.0, 1e3, 1e6, 1e12, 1e15, 1e100, 1e308])


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(name=st.sampled_from(NAMES), value=magnitudes, sign=st.sampled_from([1.0, -1.0]))
def test_any_parameter_value_is_answered_by_the_contract(capsys, name, value, sign):
    status, out, err = run(
        capsys, "spectrum", "--order", "4", "--count", "3", "--json", "--set", f"{name}={sign * value!r}"
    )
    assert_contract(status, err)
    if status == 0:
        data = strict(out)
        assert data["parameters"][name] == sign * value
    else:
        assert name in err or "degenerate" in err


def extreme(option: str, value: float) -> list[str]:
    """A command line that puts `value` into one airspeed option."""
    v = repr(value)
    return {
        "airspeed": ["spectrum", "--order", "3", "--json", "--airspeed", v],
        "speed-ratio": ["spectrum", "--order", "3", "--json", "--speed-ratio", v],
        "speed-range": ["flutter", "--order", "3", "--json", "--speed-range", f"0:{v}"],
        "speeds": ["margins", "--order", "3", "--no-disk", "--quiet", "--speeds", f"0:{v}:2"],
        "gust-airspeed": ["gust", "--order", "3", "--json", "--profile", "step", "--airspeed", v],
        "gust-amplitude": ["gust", "--order", "3", "--json", "--profile", "1-cos", f"--amplitude={v}"],
        "gust-duration": ["gust", "--order", "3", "--json", "--profile", "step", "--duration", v],
        "turbulence-airspeed": ["gust", "--order", "3", "--json", "--profile", "turbulence", "--airspeed", v],
        "design-airspeed": [
            "design",
            "--order",
            "3",
            "--json",
            "--method",
            "lqg",
            "--modes",
            "1",
            "--airspeed",
            v,
        ],
    }[option]


@settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    option=st.sampled_from(
        [
            "airspeed",
            "speed-ratio",
            "speed-range",
            "speeds",
            "gust-airspeed",
            "gust-amplitude",
            "gust-duration",
            "turbulence-airspeed",
            "design-airspeed",
        ]
    ),
    value=magnitudes,
)
def test_extreme_airspeeds_and_ranges(capsys, option, value):
    status, out, err = run(capsys, *extreme(option, value))
    assert_contract(status, err)
    if status == 0 and "--json" in extreme(option, value):
        strict(out)


FLAPS = [
    "--preset",
    "goland",
    "--order",
    "3",
    "--set",
    "k1=3000",
    "--set",
    "k2=3000",
    "--flap",
    "aileron:4.5:6.096:0.25",
]


def test_json_outputs_are_strict(capsys, tmp_path):
    for args in (
        ["spectrum", "--json", "--order", "4"],
        ["flutter", "--json", "--order", "4", "--speed-range", "0:500"],
        [
            "certify",
            "--json",
            "--order",
            "4",
            "--eps1",
            "0",
            "--eps2",
            "0",
            "--quiet",
            "--speed-range",
            "0:500",
        ],
        ["flutter", "--json", "--order", "3", "--k1-grid", "0:5000:2", "--k2-grid", "0:2500:2", "--quiet"],
        ["gust", "--json", "--order", "3", "--profile", "turbulence"],
        ["gust", "--json", "--order", "3", "--profile", "tuned", "--preset", "goland"],
        ["design", "--json", "--order", "3", "--method", "hinf", "--modes", "2"],
        ["flutter", *FLAPS, "--json", "--through-flaps", "--speed-range", "30:300", "--method", "pk"],
        [
            "flutter",
            *FLAPS,
            "--json",
            "--through-flaps",
            "--method",
            "pk",
            "--speed-range",
            "30:200",
            "--quiet",
        ]
        + ["--set", "aerodynamics=dlm", "--set", "panels_chordwise=4", "--set", "panels_spanwise=8"],
        ["gust", *FLAPS, "--json", "--saturation", "0.0349:0.349", "--profile", "1-cos", "--gradient", "30"],
        ["design", *FLAPS, "--json", "--through-flaps", "--method", "lqg", "--airspeed", "150"],
        ["robust", "--json", "--order", "3", "--samples", "4", "--replicates", "2", "--quiet"],
    ):
        status, out, err = run(capsys, *args)
        assert status == 0 and err == "", err
        data = strict(out)
        keys = set(data) if isinstance(data, dict) else set(data[0])
        undocumented = {k for k in keys if f"`{k}`" not in REFERENCE and f'"{k}"' not in REFERENCE}
        assert not undocumented, (args[0], undocumented)  # docs/cli.md names every JSON key
    status, out, _ = run(capsys, "certify", "--json", "--order", "4", "--eps1", "0", "--eps2", "0", "--quiet")
    data = strict(out)
    assert data["assumption_holds"] is False and data["rate"] is None and data["conservatism"] is None
    assert set(data) >= CERTIFY_KEYS and data["certified_speed"] == 0.0


# --- output paths ------------------------------------------------------------------------------------


@pytest.fixture
def existing(tmp_path):
    """An existing output file with a known content and mode 0644."""
    path = tmp_path / "old.png"
    path.write_bytes(b"old content")
    path.chmod(0o644)
    return path


@pytest.mark.parametrize(
    "bad",
    ["{dir}", "{file}/sub.csv", "{dir}/missing/x.csv", "/proc/aeroflex.csv", "", "{readonly}/x.csv"],
)
def test_a_failed_run_leaves_existing_files_as_they_were(capsys, tmp_path, existing, bad):
    readonly = tmp_path / "ro"
    readonly.mkdir()
    readonly.chmod(0o555)
    target = bad.format(dir=tmp_path, file=existing, readonly=readonly)
    try:
        status, out, err = run(
            capsys, "locus", "--vary", "k1", "--order", "3", "--out", str(existing), "--csv", target
        )
    finally:
        readonly.chmod(0o755)
    if os.geteuid() == 0 and bad == "{readonly}/x.csv":  # root writes anywhere: the run succeeds
        assert status == 0
        return
    assert status == 2 and "--csv" in err and "Traceback" not in err and len(err.splitlines()) == 1
    assert existing.read_bytes() == b"old content"
    leftovers = [p for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]
    assert leftovers == []


def test_outputs_keep_the_mode_of_a_plain_write(capsys, tmp_path, existing):
    csv = tmp_path / "new.csv"
    old = os.umask(0o022)
    try:
        assert main(["locus", "--vary", "k1", "--order", "3", "--out", str(existing), "--csv", str(csv)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(existing.stat().st_mode) == 0o644 and existing.read_bytes()[:4] == b"\x89PNG"
    assert stat.S_IMODE(csv.stat().st_mode) == 0o644


def test_the_same_file_for_two_outputs_is_refused(capsys, tmp_path):
    path = tmp_path / "x"
    status, _, err = run(capsys, "locus", "--vary", "k1", "--out", str(path), "--csv", str(path))
    assert status == 2 and "the same file" in err and not path.exists()


def test_report_refuses_folders_it_would_destroy(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("precious")
    for out in (".", str(tmp_path.parent), "mine", ""):
        status, _, err = run(capsys, "report", "--quick", "--only", "spectrum", "--out", out)
        assert status == 2 and "--out" in err and len(err.splitlines()) == 1
    assert (tmp_path / "mine" / "thesis.tex").read_text() == "precious"


# --- parameter files ---------------------------------------------------------------------------------


def test_parameter_files_that_are_not_regular_utf8_toml(capsys, tmp_path):
    binary = tmp_path / "random.toml"
    binary.write_bytes(bytes(range(256)) * 4)
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    huge = tmp_path / "huge.toml"
    huge.write_text("# " + "x" * (2 << 20))
    deep = tmp_path / "deep.toml"
    deep.write_text('preset = "paper"\n[wing]\nEI = "stiff"\n')
    for path, message in (
        (binary, "not UTF-8"),
        (fifo, "not a regular file"),
        (tmp_path, "not a regular file"),
        (huge, "more than"),
        (deep, "must be a real number"),
    ):
        status, _, err = run(capsys, "spectrum", "--params", str(path))
        assert status == 2 and message in err and len(err.splitlines()) == 1, err


# --- environment, ignored options, warnings ------------------------------------------------------------


@pytest.mark.slow  # two fresh interpreters
def test_a_bad_matplotlib_backend_only_stops_the_window(tmp_path):
    env = dict(os.environ, MPLBACKEND="nonsense")
    drawn = subprocess.run(
        [sys.executable, "-m", "aeroflex", "locus", "--vary", "k1", "--order", "3", "--out", "k.png"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    assert drawn.returncode == 0 and drawn.stderr == "" and (tmp_path / "k.png").exists()
    window = subprocess.run(
        [sys.executable, "-m", "aeroflex", "explore"], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert window.returncode == 2 and "MPLBACKEND = 'nonsense'" in window.stderr
    assert len(window.stderr.splitlines()) == 1


def test_options_that_do_not_apply_are_refused_or_honoured(capsys, tmp_path):
    status, _, err = run(
        capsys, "locus", "--vary", "airspeed", "--airspeed", "100", "--out", str(tmp_path / "a.png")
    )
    assert status == 2 and "--airspeed" in err
    csv = tmp_path / "f.csv"
    assert main(["flutter", "--order", "4", "--speed-range", "0:7200", "--open-loop", "--csv", str(csv)]) == 0
    header = csv.read_text().splitlines()
    assert header[0].startswith("speed,speed_ratio,kind") and "flutter" in header[1]


def test_successful_runs_print_no_warnings(capsys, tmp_path):
    status, _, err = run(capsys, "certify", "--order", "4", "--eps1", "0", "--eps2", "0", "--quiet")
    assert status == 0 and err == ""
    status, _, err = run(
        capsys, "locus", "--vary", "ray", "--set", "k1=0", "--set", "k2=0", "--out", str(tmp_path / "r.png")
    )
    assert status == 2 and "no ray" in err and not (tmp_path / "r.png").exists()
    import warnings

    with warnings.catch_warnings():  # a locus with no branch right of the cutoff draws an empty legend
        warnings.simplefilter("error")
        status, _, err = run(
            capsys,
            "locus",
            "--vary",
            "airspeed",
            "--range",
            "0:300",
            "--order",
            "3",
            "--quiet",
            "--set",
            "l=3",
            "--out",
            str(tmp_path / "u.png"),
        )
    assert status == 0 and err == ""


def test_messages_name_what_the_user_gave(capsys):
    status, _, err = run(capsys, "flutter", "--set", "U_ref=1e308")
    assert status == 2 and "U_ref = 1e+308" in err
    status, _, err = run(capsys, "flutter", "--speed-range", "0:1e-300")
    assert status == 2 and "0:1e-300" in err


def test_sizes_are_refused_before_the_work(capsys):
    for args, message in (
        (["spectrum", "--order", "100000"], "from 1 to 64"),
        (["margins", "--speeds", "0:480:100000"], "100000 points"),
        (["flutter", "--k1-grid", "0:1:1000", "--k2-grid", "0:1:1000"], "1000000 points"),
    ):
        status, _, err = run(capsys, *args)
        assert status == 2 and message in err, err


# --- the ordering of the spectrum ----------------------------------------------------------------------


@pytest.mark.parametrize("order, overrides", [(40, {}), (8, {"eta_w": 1e3}), (24, {"eta_phi": 10.0})])
def test_the_first_eigenvalue_is_the_spectral_abscissa(order, overrides):
    spec = spectrum_of(Model.build(preset("paper").replace(**overrides), order))
    assert spec.eigenvalues[0].real == spec.eigenvalues.real.max()
    assert np.all(np.diff(spec.eigenvalues.real) <= 1e-9 * np.abs(spec.eigenvalues[1:]))


def test_conjugates_stay_adjacent_positive_first():
    values = sort_eigenvalues(np.array([-1 - 2j, -1 + 2j, -60 + 49j, -60 - 49j, 0.0, -1.0 + 1e-20j]))
    assert values[0] == 0.0
    assert values[1] == -1 + 1e-20j and values[2] == -1 + 2j and values[3] == -1 - 2j
    assert values[4] == -60 + 49j and values[5] == -60 - 49j


@pytest.mark.parametrize(
    "base", ["paper", pytest.param("goland", marks=pytest.mark.slow)]
)  # goland: also the Theodorsen file test
def test_every_subcommand_runs_on_a_parameter_file_whose_name_has_dots(capsys, tmp_path, base):
    """Labels hold the file name; python-control system names are made safe from them. certify
    names no system and takes a parameter file the same way (its run is long: see the slow test)."""
    path = tmp_path / f"wing.{base}.v1.2.toml"
    path.write_text(f'preset = "{base}"\n')
    common = ["--params", str(path), "--order", "3"]
    runs = [
        ["spectrum", "--json"],
        ["locus", "--vary", "k1", "--out", str(tmp_path / "k1.png"), "--quiet"],
        ["flutter", "--json", "--open-loop"],
        ["margins", "--speed-ratios", "0.5:1:2", "--quiet", "--no-disk"],
        ["gust", "--profile", "1-cos", "--json"],
        ["gust", "--profile", "turbulence", "--json", "--spectrum", "dryden"],
        ["design", "--method", "lqr", "--modes", "1", "--json"],
        ["robust", "--samples", "8", "--replicates", "2", "--json", "--quiet", "--open-loop"],
        ["report", "--only", "spectrum", "--quick", "--quiet", "--out", str(tmp_path / "report")],
    ]
    for args in runs:
        status, out, err = run(capsys, *args, *common)
        assert status == 0, (args, err)
        assert "Traceback" not in err
        if "--json" in args:
            strict(out)


@pytest.mark.slow
def test_certify_runs_on_a_parameter_file_whose_name_has_dots(capsys, tmp_path):
    path = tmp_path / "wing.paper.v1.toml"
    path.write_text('preset = "paper"\n')
    status, out, err = run(capsys, "certify", "--json", "--quiet", "--order", "3", "--params", str(path))
    assert status == 0, err
    strict(out)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["gust", "--profile", "turbulence", "--amplitude", "-5"], "must be > 0"),
        (["spectrum", "--params", ""], "empty name"),
        (
            ["flutter", "--preset", "goland", "--method", "pk", "--open-loop", "--speed-range=0:1e-300"],
            "wide",
        ),
        (["flutter", "--preset", "goland", "--method", "k", "--open-loop", "--speed-range=0:1e-300"], "wide"),
        (
            ["robust", "--executor", "dask://localhost:notaport", "--samples", "16", "--replicates", "2"],
            "notaport",
        ),
        (["robust", "--executor", "threads"], "processes or dask"),
        (["gust", "--profile", "step", "--airspeed", "2.4e8"], "airspeed = 2.4e+08"),
        (["gust", "--profile", "1-cos", "--airspeed", "1e-300"], "airspeed = 1e-300"),
    ],
)
def test_inputs_the_hostile_probe_found_are_one_line(capsys, argv, needle):
    status, _, err = run(capsys, *argv)
    assert status == 2 and needle in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("table", ["", 'EI = {distribution = "uniform", low = -2e8, high = -1e8}'])
def test_uncertainty_tables_that_name_nothing_valid_are_refused(capsys, tmp_path, table):
    path = tmp_path / "u.toml"
    path.write_text(f'preset = "paper"\n[uncertainty]\n{table}\n')
    status, _, err = run(capsys, "robust", "--params", str(path), "--samples", "16", "--replicates", "2")
    assert status == 2 and "uncertainty" in err and len(err.strip().splitlines()) == 1, err


def test_outputs_the_system_cannot_take_are_one_line(capsys, tmp_path):
    long_name = str(tmp_path / ("a" * 300 + ".csv"))
    status, _, err = run(capsys, "flutter", "--csv", long_name)
    assert status == 2 and "--csv" in err and "too long" in err
    at_the_limit = tmp_path / ("b" * 250 + ".csv")
    assert run(capsys, "flutter", "--open-loop", "--csv", str(at_the_limit))[0] == 0 and at_the_limit.exists()
    deep = tmp_path / "deep.toml"
    deep.write_text('preset = "paper"\nEI = ' + "[" * 5000 + "]" * 5000 + "\n")
    status, _, err = run(capsys, "spectrum", "--params", str(deep))
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_full_device_and_signals_are_one_line_and_leave_no_trace(capsys, tmp_path):
    import signal
    import time

    if os.path.exists("/dev/full"):
        with open("/dev/full", "w") as device:
            saved, sys.stdout = sys.stdout, device
            try:
                status = main(["spectrum", "--order", "3"])
            finally:
                sys.stdout = saved
        assert status == 2
    csv = tmp_path / "grid.csv"
    for sig, status in ((signal.SIGTERM, 143),):  # SIGINT: the slow process-pool test
        process = subprocess.Popen(
            [sys.executable, "-m", "aeroflex", "flutter", "--k1-grid", "0:5000:40", "--k2-grid", "0:5000:40"]
            + ["--csv", str(csv), "--quiet"],
            stderr=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            text=True,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        while not list(tmp_path.glob(".*.tmp")) and process.poll() is None:
            time.sleep(0.05)  # the output is staged: the work has started
        process.send_signal(sig)
        _, err = process.communicate(timeout=60)
        assert process.returncode == status and len(err.strip().splitlines()) == 1, err
        assert not list(tmp_path.iterdir())


class deadline:
    """Fail a block that runs longer than `seconds` (the inputs that used to hang)."""

    def __init__(self, seconds: float):
        self.seconds = seconds

    def __enter__(self):
        import signal

        def expire(signum, frame):
            raise TimeoutError(f"no answer within {self.seconds} s")

        self.previous = signal.signal(signal.SIGALRM, expire)
        signal.setitimer(signal.ITIMER_REAL, self.seconds)

    def __exit__(self, *exc):
        import signal

        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, self.previous)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (
            ["flutter", "--preset", "goland", "--set", "chord=1e12", "--speed-range", "0:300", "--open-loop"],
            "chord",
        ),
        (
            [
                "flutter",
                "--preset",
                "goland",
                "--set",
                "lift_slope=1e12",
                "--speed-range",
                "0:300",
                "--open-loop",
            ],
            "degenerate",
        ),
        (["design", "--method", "hinf", "--effort-force", "1e-9"], "effort force 1e-09"),
        (["design", "--method", "hinf", "--sensor-noise", "1e-9"], "sensor noise 1e-09"),
        (["design", "--method", "hinf", "--order", "64", "--modes", "64"], "modes = 64"),
    ],
)
def test_inputs_that_hung_are_answered_in_bounded_time(capsys, argv, needle):
    with deadline(60):
        status, _, err = run(capsys, *argv)
    assert status == 2 and needle in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv",
    [
        ["certify", "--set", "alpha_phi=1e9", "--quiet"],
        ["flutter", "--preset", "goland", "--method", "pk", "--order", "64", "--quiet"],
    ],
)
def test_long_inputs_that_hung_answer_in_bounded_time(capsys, argv):
    with deadline(300):
        status, _, err = run(capsys, *argv)
    assert status == 0, err


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["gust", "--set", "U_ref=1e12", "--profile", "1-cos"], "airspeed = 1e+12"),
        (["spectrum", "--set", "x_c=1e6"], "x_c = 1e+06"),
        (["spectrum", "--preset", "goland", "--set", "x_c=1e4"], "section's radius of gyration"),
    ],
)
def test_errors_name_the_parameter_that_caused_them(capsys, argv, needle):
    status, _, err = run(capsys, *argv)
    assert status == 2 and needle in err and len(err.strip().splitlines()) == 1, err


def test_a_huge_integer_in_a_file_is_named_and_shortened(capsys, tmp_path):
    for name, base in (("lags", "goland"), ("EI", "paper")):
        path = tmp_path / f"{name}.toml"
        path.write_text(f'preset = "{base}"\n{name} = {"9" * 400}\n')
        status, _, err = run(capsys, "spectrum", "--params", str(path))
        assert status == 2 and f"parameter {name} = 999" in err and "400 digits" in err and len(err) < 300, (
            err
        )


@pytest.mark.parametrize("eta", ["1e4", "1e12"])
def test_damping_beyond_double_precision_is_refused_not_called_unstable(capsys, eta):
    """With η = 1e12 s the eigenvalues near the abscissa are round-off (a spectral abscissa of +200 1/s
    was printed for a wing whose true slowest rate is −1/η); it is refused naming eta_w."""
    for command in (["spectrum"], ["gust", "--profile", "step"]):
        status, _, err = run(capsys, *command, "--set", f"eta_w={eta}")
        assert status == 2 and "eta_w" in err and len(err.strip().splitlines()) == 1, err


def test_large_kelvin_voigt_damping_still_converges_to_its_slow_rate():
    spec = spectrum_of(Model.build(preset("paper").replace(eta_w=100.0), 8), closed_loop=False)
    assert spec.spectral_abscissa == pytest.approx(-1 / 100.0, rel=1e-3)


@pytest.mark.slow
def test_ctrl_c_stops_a_process_pool_run_promptly():
    """Queued chunks are cancelled: the run ends within seconds of Ctrl-C, not when the queue is done."""
    import signal
    import time

    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "aeroflex",
            "robust",
            "--executor",
            "processes",
            "--samples",
            "4000",
            "--quiet",
        ],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    time.sleep(8)
    assert process.poll() is None
    start = time.monotonic()
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130 and "interrupted" in err
    assert time.monotonic() - start < 10
