"""The coupled system: SSP packages, Ecos against the FMPy master, the bump, and the coupling
accuracy against the standalone 2-DOF landing (docs/oleostrut.md §8.2). Reduced run lengths."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from oleostrut.configurations import parameters
from oleostrut.cosim.ecos import run_ecos
from oleostrut.cosim.example import ENGINE_TOLERANCE, compare, run_scenario
from oleostrut.cosim.master import System, run_ssp
from oleostrut.ssp.build import validate_ssp
from oleostrut.ssp.system import GEARS, MAIN_SHARE, NOSE_SHARE, SCENARIOS

G = 9.80665


@pytest.mark.parametrize("name", sorted(SCENARIOS) + ["coupling-check"])
def test_packages_are_valid_ssp(ssp, name):
    assert validate_ssp(ssp(name)) == []


def test_oleostrut_integer_is_oleostrut(ssp, fmu):
    """OleoStrutI differs from OleoStrut only in the declared type of two parameters (and in
    holding its inputs at their extrapolation after a step, which this master never reads)."""
    rec = [("gear", "strut.force"), ("gear", "strut.stroke"), ("airframe", "heave.position")]
    a = run_ssp(ssp("coupling-check"), 0.1, 1e-3, rec)
    b = run_ssp(
        ssp("coupling-check"), 0.1, 1e-3, rec, replace={"OleoStrutI.fmu": fmu("OleoStrut.fmu")}
    )
    for k, _ in [("gear.strut.force", 0), ("gear.strut.stroke", 0), ("airframe.heave.position", 0)]:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("name", ["landing-pitched", "landing-rolled"])
def test_ecos_and_fmpy_agree(ssp, name):
    runs = run_scenario(SCENARIOS[name], ssp(name)[: -len(name) - 5], stop_time=0.3, fine=False)
    m = compare(runs)
    assert m["engines"] <= ENGINE_TOLERANCE
    assert m["peak"] > 5e4  # the touchdown happened


def test_level_landing_is_symmetric_and_loads_the_gears(ssp):
    runs = run_scenario(SCENARIOS["landing-level"], ssp("landing-level")[:-18], stop_time=0.3)
    e = runs["ecos"]
    assert np.array_equal(e["left.strut.force"], e["right.strut.force"])
    assert np.max(np.abs(e["airframe.roll.angle"])) == 0.0
    m = compare(runs)
    assert m["peak_vs_fine"] < 1e-2  # Ecos at 1 ms vs Gauss-Seidel + derivatives at 0.25 ms


def test_level_landing_obeys_the_airframe_impulse_balance(ssp, fmu):
    """Newton for the rigid airframe, independent of the struts: the FMPy master holds each gear
    force over its communication step (Gauss-Seidel, no derivatives), so the heave momentum
    gained is exactly h * sum of the forces at the communication points minus the weight net of
    lift: M (v(T) - v(0)) = h sum_k sum_i F_i(t_k) - (1 - lambda) M g T, to the airframe's
    integration tolerance."""
    scenario = SCENARIOS["landing-level"]
    h, stop = 1e-3, 0.3
    rec = [(g, "strut.force") for g in GEARS] + [("airframe", "heave.velocity")]
    r = run_ssp(ssp("landing-level"), stop, h, rec)
    p = parameters(read_model_description(fmu("Airframe.fmu")), scenario.airframe)
    m, g, lam = p["mass"], p["gravity"], p["lift_fraction"]
    forces = sum(r[f"{gear}.strut.force"] for gear in GEARS)
    impulse = h * np.sum(forces[:-1]) - (1.0 - lam) * m * g * stop
    momentum = m * (r["airframe.heave.velocity"][-1] - r["airframe.heave.velocity"][0])
    assert np.max(forces) > (1.0 - lam) * m * g  # the gears took the landing
    assert momentum > 0.5 * m * scenario.airframe["initial.sink_speed"]  # and stopped the sink
    assert momentum == pytest.approx(impulse, rel=1e-6)


def test_master_logger_records_the_fmu_messages(ssp):
    """The master's logger goes through FMPy's logger proxy: it records the FMU's formatted
    message, not its format string (the C logger is variadic)."""
    with System(ssp("coupling-check"), logging_on=True) as system:
        with pytest.raises(FMICallException):
            system.components["gear"].set("road.height", math.nan)
        messages = system.log.messages
    assert messages, "nothing was logged"
    status, category, text = messages[-1]
    assert status == 3 and category == "logStatusError"  # fmi2Error
    assert "road.height" in text and "NaN" in text, text
    assert "%" not in text, text


def test_bump_under_the_right_main_gear(ssp):
    s = SCENARIOS["taxi-bump"]
    runs = run_scenario(s, ssp("taxi-bump")[:-14], stop_time=0.7, fine=False)
    e = runs["ecos"]
    # Static equilibrium at the start: each gear carries its share.
    for gear, share in [("nose", NOSE_SHARE), ("left", MAIN_SHARE), ("right", MAIN_SHARE)]:
        assert e[gear + ".strut.force"][0] == pytest.approx(share * G, rel=1e-3)
        assert np.max(np.abs(e[gear + ".strut.force"][:150] - share * G)) < 1e-3 * share * G
    right, left = e["right.strut.force"], e["left.strut.force"]
    assert np.max(right) > 1.2 * MAIN_SHARE * G  # the bump loads the right main gear
    assert np.max(right) - MAIN_SHARE * G > 3 * (np.max(left) - MAIN_SHARE * G)
    assert np.max(np.abs(e["airframe.roll.angle"])) > 1e-3
    assert compare(runs)["engines"] <= ENGINE_TOLERANCE


# ---- item 5: coupling accuracy -------------------------------------------------------------

T5 = 0.2


@pytest.fixture(scope="module")
def standalone(fmu):
    """The standalone 2-DOF landing (§8.2) of the same strut, sampled at 0.125 ms."""
    r = simulate_fmu(
        fmu("OleoStrut.fmu"),
        stop_time=T5,
        step_size=1.25e-4,
        output_interval=1.25e-4,
        output=["strut.force", "strut.stroke"],
    )
    t_pk = r["time"][np.argmax(r["strut.stroke"])]
    return r["time"], r["strut.force"], t_pk


def coupling_error(ssp, standalone, h, **kw):
    """max |F_cosim - F_standalone| / F_peak over the first compression (t <= t_pk)."""
    t, f, t_pk = standalone
    run = run_ssp(ssp("coupling-check"), T5, h, [("gear", "strut.force")], **kw)
    m = int(round(h / 1.25e-4))
    assert np.allclose(run["time"], t[::m], atol=1e-12)
    first = run["time"] <= t_pk
    return np.max(np.abs(run["gear.strut.force"] - f[::m])[first]) / np.max(f)


def test_coupling_reproduces_the_standalone_landing(ssp, standalone):
    e1 = coupling_error(ssp, standalone, 1e-3)
    e4 = coupling_error(ssp, standalone, 2.5e-4)
    d1 = coupling_error(ssp, standalone, 1e-3, derivatives=True)
    d4 = coupling_error(ssp, standalone, 2.5e-4, derivatives=True)
    print(f"coupling error: h=1ms {e1:.2e}, 0.25ms {e4:.2e}; with derivatives {d1:.2e}, {d4:.2e}")
    assert e1 < 1e-2  # the stated tolerance at 1 ms macro steps (measured 7.1e-3)
    assert e4 < 0.3 * e1  # first order: 4x smaller step, about 4x smaller error
    assert d1 < 5e-3
    assert d4 < 0.1 * d1  # with input derivatives the error falls faster (measured 8e-5)


def test_ecos_reproduces_the_standalone_landing(ssp, standalone):
    t, f, t_pk = standalone
    e = run_ecos(ssp("coupling-check"), "coupling-check", T5, 1e-3, [("gear", "strut.force")])
    first = e["time"] <= t_pk
    assert np.max(np.abs(e["gear.strut.force"] - f[::8])[first]) / np.max(f) < 1e-2
