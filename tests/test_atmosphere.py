"""The standard atmosphere against the ICAO table, and the airspeeds of flight against their definitions."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run, strict

from aeroflex import Model, ParameterError, preset
from aeroflex.core.atmosphere import (
    KNOT,
    cas_from_tas,
    eas_from_tas,
    isa,
    tas_from_cas,
    tas_from_eas,
)

ICAO = {
    # geopotential altitude (m): temperature (K), pressure (Pa), density (kg/m³), speed of sound (m/s)
    0.0: (288.15, 101325.0, 1.2250, 340.294),
    5000.0: (255.65, 54019.9, 0.73612, 320.529),
    11000.0: (216.65, 22632.1, 0.36392, 295.070),
    20000.0: (216.65, 5474.89, 0.088035, 295.070),
}
"""ICAO Doc 7488 (the standard atmosphere, 1993) at four altitudes, to its printed digits."""


@pytest.mark.parametrize("altitude", list(ICAO))
def test_isa_is_the_icao_table(altitude):
    temperature, pressure, density, sound = ICAO[altitude]
    air = isa(altitude)
    assert float(air.temperature) == pytest.approx(temperature, abs=0.005)
    assert float(air.pressure) == pytest.approx(pressure, rel=5e-6)
    assert float(air.density) == pytest.approx(density, rel=2e-5)
    assert float(air.speed_of_sound) == pytest.approx(sound, abs=0.001)


def test_the_atmosphere_takes_arrays_and_an_offset():
    air = isa(np.array([0.0, 11000.0]))
    assert air.density.shape == (2,)
    hot = isa(np.array([0.0, 11000.0]), delta_isa=15.0)
    # at the same pressure the density falls as T / (T + ΔISA) and the sound speed grows as √T
    np.testing.assert_allclose(hot.pressure, air.pressure)
    np.testing.assert_allclose(hot.density, air.density * air.temperature / (air.temperature + 15.0))
    np.testing.assert_allclose(
        hot.speed_of_sound, air.speed_of_sound * np.sqrt(hot.temperature / air.temperature)
    )


def test_the_airspeeds_of_flight():
    sea, high = isa(0.0), isa(11000.0)
    tas = np.array([50.0, 150.0, 250.0])
    # EAS = TAS √(ρ/ρ₀) exactly, and CAS = EAS = TAS at sea level
    np.testing.assert_allclose(eas_from_tas(tas, high), tas * np.sqrt(0.3639176 / 1.225), rtol=1e-6)
    np.testing.assert_allclose(cas_from_tas(tas, sea), tas, rtol=1e-5)
    np.testing.assert_allclose(tas_from_eas(eas_from_tas(tas, high), high), tas, rtol=1e-12)
    np.testing.assert_allclose(tas_from_cas(cas_from_tas(tas, high), high), tas, rtol=1e-10)
    # aloft CAS lies above EAS (the compressibility of the pitot's air), and Mach is TAS over a
    assert (cas_from_tas(tas, high) > eas_from_tas(tas, high)).all()
    assert float(high.mach(295.07)) == pytest.approx(1.0, rel=1e-5)
    assert abs(KNOT / 0.514444 - 1) < 1e-6


@pytest.mark.parametrize(
    "altitude, message",
    [
        (-1.0, "from 0 to 20000 m"),
        (20001.0, "from 0 to 20000 m"),
        (float("nan"), "altitude = nan"),
        (1e308, "altitude"),
    ],
)
def test_an_altitude_out_of_the_atmosphere_is_one_line(altitude, message):
    with pytest.raises(ParameterError, match=message):
        isa(altitude)
    with pytest.raises(ParameterError, match="delta_isa"):
        isa(0.0, delta_isa=float("inf"))


def test_flutter_at_an_altitude_is_the_run_at_its_isa_density(capsys):
    """``flutter --altitude 11000`` equals ``--set air_density=`` the ISA density at 11 km, says that its
    speeds are TAS and gives the first instability's EAS."""
    import json

    from aeroflex.cli import main

    base = ["flutter", "--preset", "goland", "--method", "pk", "--speed-range", "0:400", "--json"]
    assert main([*base, "--altitude", "11000"]) == 0
    aloft = json.loads(capsys.readouterr().out)
    density = float(isa(11000.0).density)
    assert main([*base, "--set", f"air_density={density!r}"]) == 0
    same = json.loads(capsys.readouterr().out)
    assert aloft["speed"] == same["speed"] and aloft["divergence_speed"] == same["divergence_speed"]
    flight = aloft["flight"]
    assert flight["airspeeds"] == "TAS" and flight["density"] == pytest.approx(0.363918, rel=1e-5)
    assert flight["speed_eas"] == pytest.approx(aloft["first"]["speed"] * np.sqrt(density / 1.225), rel=1e-12)
    assert main(["flutter", "--altitude", "3000"]) == 2  # the paper's coefficient law takes no density
    assert "the coefficient law takes its coefficients at U_ref" in capsys.readouterr().err


def test_matched_point_flutter_matches_the_lattices_mach_to_the_flight_mach():
    """Under the doublet lattice the Mach number follows V_f / a(h) to a fixed point: the lattice's Mach and
    the flight Mach agree to 1e-6, and a p-k run at that Mach gives that Mach back (an independent run)."""
    from aeroflex import Model, pk_flutter, preset
    from aeroflex.analysis.matched import matched_flutter

    params = preset("goland").replace(aerodynamics="dlm", panels_chordwise=4, panels_spanwise=8)
    found = matched_flutter(params, 5000.0, (0.0, 400.0), order=6)
    assert found.matched and found.kind == "flutter"
    lattice, flight = found.iterations[-1]
    assert abs(lattice - flight) <= 1e-6 and found.mach == flight
    again = pk_flutter(
        Model.build(params.replace(air_density=found.density, mach=found.mach), 6), (0.0, 400.0)
    )
    assert again.speed / found.speed_of_sound == pytest.approx(found.mach, abs=2e-6)
    assert found.speed_eas == pytest.approx(found.speed_tas * np.sqrt(found.density / 1.225), rel=1e-12)
    # Mach moves the flutter speed: the point at Mach 0 is a different one
    assert abs(found.iterations[0][1] - found.mach) > 1e-3


def test_strip_theory_needs_no_matching():
    """Strip theory is Mach-free: the matched point is the one run at the altitude's ISA density."""
    from aeroflex import Model, pk_flutter, preset
    from aeroflex.analysis.matched import matched_flutter

    found = matched_flutter(preset("goland"), 11000.0, (0.0, 500.0))
    density = float(isa(11000.0).density)
    run = pk_flutter(Model.build(preset("goland").replace(air_density=density), 8), (0.0, 500.0))
    assert not found.matched and found.iterations.shape == (0, 2)
    assert found.speed_tas == run.speed and found.mach == pytest.approx(run.speed / 295.0695, rel=1e-6)


def test_a_flight_condition_converts_its_airspeed_and_refuses_in_one_line():
    from aeroflex.core.atmosphere import flight

    aloft = flight(7000.0, eas=130.0)
    assert aloft.eas == pytest.approx(130.0, rel=1e-12)
    assert aloft.tas == pytest.approx(130.0 / np.sqrt(aloft.density / 1.225), rel=1e-12)
    assert flight(7000.0, mach=0.6).tas == pytest.approx(0.6 * float(isa(7000.0).speed_of_sound), rel=1e-14)
    assert flight(7000.0, cas=aloft.cas).tas == pytest.approx(aloft.tas, rel=1e-9)
    low = flight(0.0, tas=150.0)
    assert low.cas == pytest.approx(low.eas, rel=1e-4) and low.given == "tas"
    for kwargs, message in [
        (dict(eas=1.0, mach=0.1), "give one airspeed"),
        (dict(), "give one airspeed"),
        (dict(mach=0.99), "above Mach 0.95"),
        (dict(eas=-1.0), "eas = -1.0: must be a finite airspeed"),
        (dict(tas=float("nan")), "must be a finite airspeed"),
    ]:
        with pytest.raises(ParameterError, match=message):
            flight(1000.0, **kwargs)


def test_a_flight_on_the_command_line_is_the_run_at_its_density_and_tas(capsys):
    """``--altitude H --eas E`` is ``--set air_density=ρ(H) --airspeed TAS``; under the lattice ``--mach``
    also sets the lattice's Mach number; gust's altitude sets the density too."""
    from aeroflex.core.atmosphere import flight

    aloft = flight(5000.0, eas=120.0)
    status, out, _ = run(
        capsys,
        "spectrum",
        "--preset",
        "goland",
        "--order",
        "4",
        "--altitude",
        "5000",
        "--eas",
        "120",
        "--json",
    )
    ours = strict(out)
    assert ours["flight"]["tas"] == pytest.approx(aloft.tas, rel=1e-12)
    status, out, _ = run(
        capsys, "spectrum", "--preset", "goland", "--order", "4", "--set", f"air_density={aloft.density!r}",
        "--airspeed", repr(aloft.tas), "--json",
    )  # fmt: skip
    assert ours["eigenvalues"] == strict(out)["eigenvalues"]
    lattice = ["--preset", "goland", "--order", "4", "--set", "aerodynamics=dlm"]
    lattice += ["--set", "panels_chordwise=4", "--set", "panels_spanwise=8"]
    fast = flight(3000.0, mach=0.5)
    status, out, err = run(capsys, "spectrum", *lattice, "--altitude", "3000", "--mach", "0.5", "--json")
    assert status == 0, err
    matched = strict(out)
    status, out, _ = run(
        capsys, "spectrum", *lattice, "--set", f"air_density={fast.density!r}", "--set", "mach=0.5",
        "--airspeed", repr(fast.tas), "--json",
    )  # fmt: skip
    assert matched["eigenvalues"] == strict(out)["eigenvalues"]
    status, out, _ = run(
        capsys, "gust", "--preset", "goland", "--order", "4", "--altitude", "8000", "--eas", "100", "--json"
    )
    from aeroflex.loads.profiles import gust_response

    at_8000 = flight(8000.0, eas=100.0)
    model = Model.build(preset("goland").replace(air_density=at_8000.density), 4)
    direct = gust_response(model, "tuned", airspeed=at_8000.tas, altitude=8000.0)
    assert strict(out)["peaks"] == pytest.approx(direct.to_dict()["peaks"], rel=1e-12)
    status, out, err = run(capsys, "spectrum", "--preset", "goland", "--mach", "2")
    assert status == 2 and "--mach = 2: above Mach 0.95" in err


def test_a_static_speed_at_an_altitude_is_the_sea_level_one_in_eas(capsys):
    """Reversal is static: ½ρU² alone sets it, so at an altitude its TAS is the sea-level one times
    √(ρ₀/ρ), exactly as the EAS definition says."""
    base = ["reversal", "--preset", "goland", "--order", "4", "--flap", "a:4.5:6.096:0.25", "--json"]
    status, out, _ = run(capsys, *base)
    sea = strict(out)["reversal_speed"]
    status, out, _ = run(capsys, *base, "--altitude", "6000")
    aloft = strict(out)
    assert aloft["flight"] == {
        "altitude": 6000.0,
        "density": pytest.approx(0.659697, rel=1e-5),
        "airspeeds": "TAS",
    }
    assert aloft["reversal_speed"] == pytest.approx(
        sea * np.sqrt(1.225 / aloft["flight"]["density"]), rel=1e-9
    )
