"""The coupled system: SSP packages, Ecos against the FMPy master, the bump, and the coupling
accuracy against the standalone 2-DOF landing (docs/oleostrut.md §8.2), and the whole time series
of the gear forces against a finer macro step. Reduced run lengths. Every numeric assertion
prints its values and its bound."""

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


def below(name, value, bound):
    assert value < bound, f"{name}: {value:.3e} not below {bound:.3e}"


def at_most(name, value, bound):
    assert value <= bound, f"{name}: {value:.3e} above {bound:.3e}"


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
    at_most("Ecos vs FMPy max|dF|/F_peak", m["engines"], ENGINE_TOLERANCE)
    assert m["peak"] > 5e4, f"peak gear force {m['peak']:.4g} N: no touchdown (bound 5e4 N)"


def test_level_landing_is_symmetric_and_loads_the_gears(ssp):
    runs = run_scenario(SCENARIOS["landing-level"], ssp("landing-level")[:-18], stop_time=0.3)
    e = runs["ecos"]
    assert np.array_equal(e["left.strut.force"], e["right.strut.force"])
    roll = np.max(np.abs(e["airframe.roll.angle"]))
    assert roll == 0.0, f"level landing rolls: max |roll| {roll:.3e} rad (bound 0)"
    m = compare(runs)
    # Ecos at 1 ms vs Gauss-Seidel + derivatives at 0.25 ms.
    below("peak force, Ecos 1 ms vs fine, / F_peak", m["peak_vs_fine"], 1e-2)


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
    weight = (1.0 - lam) * m * g
    assert np.max(forces) > weight, f"gear forces {np.max(forces):.4g} N <= weight {weight:.4g} N"
    sink = 0.5 * m * scenario.airframe["initial.sink_speed"]
    assert momentum > sink, f"momentum gained {momentum:.4g} N s <= half the sink's {sink:.4g}"
    assert momentum == pytest.approx(impulse, rel=1e-6), (
        f"momentum {momentum:.9g} N s vs impulse {impulse:.9g} N s (rel. bound 1e-6)"
    )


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
        f0, w = e[gear + ".strut.force"][0], share * G
        assert f0 == pytest.approx(w, rel=1e-3), f"{gear}: F(0) {f0:.6g} N vs {w:.6g} N (1e-3)"
        dev = np.max(np.abs(e[gear + ".strut.force"][:150] - w))
        below(f"{gear}: max |F - share weight| before the bump (N)", dev, 1e-3 * w)
    right, left = e["right.strut.force"], e["left.strut.force"]
    w = MAIN_SHARE * G
    # The bump loads the right main gear, and much more than the left one.
    assert np.max(right) > 1.2 * w, f"right peak {np.max(right):.4g} N <= 1.2 x {w:.4g} N"
    assert np.max(right) - w > 3 * (np.max(left) - w), (
        f"right peak increment {np.max(right) - w:.4g} N <= 3 x left {np.max(left) - w:.4g} N"
    )
    roll = np.max(np.abs(e["airframe.roll.angle"]))
    assert roll > 1e-3, f"max |roll| {roll:.3e} rad (bound > 1e-3)"
    at_most("Ecos vs FMPy max|dF|/F_peak", compare(runs)["engines"], ENGINE_TOLERANCE)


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
    assert np.allclose(run["time"], t[::m], atol=1e-12), "the time grids differ"
    first = run["time"] <= t_pk
    return np.max(np.abs(run["gear.strut.force"] - f[::m])[first]) / np.max(f)


def test_coupling_reproduces_the_standalone_landing(ssp, standalone):
    e1 = coupling_error(ssp, standalone, 1e-3)
    e4 = coupling_error(ssp, standalone, 2.5e-4)
    d1 = coupling_error(ssp, standalone, 1e-3, derivatives=True)
    d4 = coupling_error(ssp, standalone, 2.5e-4, derivatives=True)
    print(f"coupling error: h=1ms {e1:.2e}, 0.25ms {e4:.2e}; with derivatives {d1:.2e}, {d4:.2e}")
    below("error at 1 ms (the stated tolerance; measured 7.1e-3)", e1, 1e-2)
    # First order: 4x smaller step, about 4x smaller error.
    below("error at 0.25 ms", e4, 0.3 * e1)
    below("error at 1 ms with derivatives", d1, 5e-3)
    # With input derivatives the error falls faster (measured 8e-5).
    below("error at 0.25 ms with derivatives", d4, 0.1 * d1)


def test_ecos_reproduces_the_standalone_landing(ssp, standalone):
    t, f, t_pk = standalone
    e = run_ecos(ssp("coupling-check"), "coupling-check", T5, 1e-3, [("gear", "strut.force")])
    first = e["time"] <= t_pk
    err = np.max(np.abs(e["gear.strut.force"] - f[::8])[first]) / np.max(f)
    below("Ecos vs standalone max|dF|/F_peak, first compression", err, 1e-2)


# ---- whole time series (issue 13 item 3) -----------------------------------------------------
# Peaks alone let a coupling bug through: with the attachment position held over each step
# instead of extrapolated with its velocity (src/strut/fmu.rs, StrutFmu::track), the pointwise
# error was 15.6 % of the peak force while the peaks passed. These tests compare the strut
# forces of all three gears over the whole pitched landing, sample by sample.

SERIES_T = 0.3
REF_STEP = 1.25e-4


@pytest.fixture(scope="module")
def pitched(ssp):
    """The pitched landing (all gears, 0.3 s): FMPy Gauss-Seidel with input derivatives at
    1, 0.5, 0.25 and 0.125 ms (the reference), FMPy Jacobi and Ecos at 1 ms (about 6 s)."""
    path = ssp("landing-pitched")
    rec = [(g, "strut.force") for g in GEARS]
    runs = {h: run_ssp(path, SERIES_T, h, rec, derivatives=True) for h in (1e-3, 5e-4, 2.5e-4)}
    runs["ref"] = run_ssp(path, SERIES_T, REF_STEP, rec, derivatives=True)
    runs["jacobi"] = run_ssp(path, SERIES_T, 1e-3, rec, scheme="jacobi")
    runs["ecos"] = run_ecos(path, "landing-pitched", SERIES_T, 1e-3, rec)
    return runs


def series_error(run, ref, step, ref_step=REF_STEP):
    """max over gears and samples of |F - F_ref| / F_peak, on the coarser grid."""
    m = int(round(step / ref_step))
    assert np.allclose(run["time"], ref["time"][::m], atol=1e-12), "the time grids differ"
    peak = max(np.max(np.abs(ref[f"{g}.strut.force"])) for g in GEARS)
    return (
        max(np.max(np.abs(run[f"{g}.strut.force"] - ref[f"{g}.strut.force"][::m])) for g in GEARS)
        / peak
    )


def test_gear_force_series_converge_with_the_macro_step(pitched):
    """Gauss-Seidel with input derivatives against the 0.125 ms reference, pointwise over the
    whole landing and all gears. Measured (0.1.0): 5.3e-3 at 1 ms, 2.1e-4 at 0.5 ms, 4.7e-5 at
    0.25 ms: second order below 1 ms (ratio 0.22 from 0.5 to 0.25 ms, where the reference's own
    error, about a fifth of the 0.25 ms one, is included). The bounds are twice the measured
    errors, and the ratio bound 0.4 lies between second (0.25) and first order (0.5)."""
    ref = pitched["ref"]
    e1, e2, e4 = (series_error(pitched[h], ref, h) for h in (1e-3, 5e-4, 2.5e-4))
    print(f"gear-force series error vs 0.125 ms: 1 ms {e1:.2e}, 0.5 ms {e2:.2e}, 0.25 ms {e4:.2e}")
    below("series error at 1 ms (measured 5.3e-3)", e1, 1.1e-2)
    below("series error at 0.5 ms (measured 2.1e-4)", e2, 4.3e-4)
    below("series error at 0.25 ms (measured 4.7e-5)", e4, 1e-4)
    below("error ratio 0.25 ms / 0.5 ms (second order: 0.25)", e4 / e2, 0.4)


def test_ecos_series_against_the_fine_reference(pitched):
    """Ecos's algorithm (Jacobi, no derivatives, 1 ms) against the reference, pointwise:
    first order in the macro step, measured 1.65e-2 of the peak force (0.1.0); the bound is
    1.5 times that. The FMPy master running the same algorithm agrees with Ecos pointwise to
    rounding (measured 4.8e-12; ENGINE_TOLERANCE)."""
    e_ecos = series_error(pitched["ecos"], pitched["ref"], 1e-3)
    e_jacobi = series_error(pitched["jacobi"], pitched["ref"], 1e-3)
    engines = series_error(pitched["ecos"], pitched["jacobi"], 1e-3, ref_step=1e-3)
    print(
        f"Ecos vs reference {e_ecos:.3e}, FMPy Jacobi vs reference {e_jacobi:.3e}, "
        f"Ecos vs FMPy Jacobi {engines:.2e}"
    )
    below("Ecos 1 ms series error vs 0.125 ms reference (measured 1.65e-2)", e_ecos, 2.5e-2)
    at_most("Ecos vs FMPy Jacobi, whole series, all gears", engines, ENGINE_TOLERANCE)
