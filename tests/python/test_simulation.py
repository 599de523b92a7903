"""simulate_fmu of OleoStrut.fmu: the default landing (MODEL.md §8.2), its independence of the
communication step, the single-stage configuration, and the semi-prepared bump (§8.3)."""

from __future__ import annotations

import fmpy
import numpy as np
import pytest

import oleostrut_metrics as om

SINGLE_STAGE = {
    "gas.primary.volume": 1.6084954386379742e-3,
    "gas.primary.pressure": 1927750.997056718,
    "gas.secondary.volume": 0.0,
}


def simulate(unzipdir, output_interval=1e-3, **kwargs):
    # output_interval is the communication step of a CS FMU; given explicitly because FMPy would
    # otherwise double the default 1 ms until the run has at most 1000 samples.
    return fmpy.simulate_fmu(unzipdir, output_interval=output_interval, **kwargs)


@pytest.fixture(scope="module")
def landing(unzipdir):
    return simulate(unzipdir)


@pytest.fixture(scope="module")
def landing_metrics(landing, params):
    return om.landing_metrics(landing, params)


def test_landing_runs_the_default_experiment(landing):
    t = landing["time"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(1.5)
    assert np.allclose(np.diff(t), 1e-3)
    for name in landing.dtype.names:
        assert np.all(np.isfinite(landing[name].astype(float))), name


def test_landing_starts_at_touchdown(landing, params):
    v0 = params["initial.sink_speed"]
    first = landing[0]
    assert first["upper.velocity"] == pytest.approx(-v0)
    assert first["lower.velocity"] == pytest.approx(-v0)
    assert first["lower.position"] == pytest.approx(0.0, abs=1e-12)
    assert first["strut.stroke"] <= 0.0  # on the top-out stop, in-air equilibrium


def test_landing_peaks_are_physical(landing_metrics, params):
    m = landing_metrics
    assert 0.1 < m.stroke_peak < 0.3, m
    assert 30e3 < m.force_peak < 200e3, m
    assert 0.05 < m.t_pk < 0.5, m
    assert m.load_factor_peak == pytest.approx(m.force_peak / (params["upper.mass"] * params["gravity"]))
    # Paper eq. 8: 0.5 for a square-wave strut that absorbs only the kinetic energy; the paper
    # reports 0.4685, this design about 0.53 (the lifted weight's potential energy adds to it).
    assert 0.2 < m.ratio < 0.6, m
    assert 0.3 < m.efficiency <= 1.0, m


def test_landing_load_factor_output_matches_strut_force(landing, params):
    expected = landing["strut.force"] / (params["upper.mass"] * params["gravity"])
    assert np.allclose(landing["load_factor"], expected, rtol=1e-12, atol=1e-12)


def test_landing_force_components_add_up(landing):
    parts = sum(landing[n] for n in ("strut.gas_force", "strut.hydraulic_force",
                                      "strut.friction_force", "strut.stop_force"))
    assert np.allclose(parts, landing["strut.force"], rtol=1e-12, atol=1e-6)


def test_landing_energy_balance_closes(landing_metrics):
    # MODEL.md §7: below 1e-5 of the touchdown kinetic energy at the default tolerance 1e-6.
    m = landing_metrics
    assert m.energy_error_max < 1e-5 * m.kinetic_energy, m.energy_error_max


def test_landing_obeys_newton_for_the_upper_mass(landing, params):
    """Impulse balance of the upper mass over the run: the mean strut force carries the lifted
    weight, M_U dv_U = (F_s - (1 - lambda) M_U g) dt. (The gear is not at rest at 1.5 s: after
    the first stroke it rebounds, and on the top-out stop it rings on the lightly damped tyre.)"""
    m_u = params["upper.mass"]
    weight = (1.0 - params["lift_fraction"]) * m_u * params["gravity"]
    t, f, v = landing["time"], landing["strut.force"], landing["upper.velocity"]
    impulse = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)) - weight * (t[-1] - t[0])
    momentum = m_u * (v[-1] - v[0])
    # The trapezoidal rule on the 1 ms output is the error here, not the FMU.
    assert impulse == pytest.approx(momentum, abs=1e-3 * m_u * params["initial.sink_speed"])


def test_static_start_under_lift_stays_in_equilibrium(unzipdir, params):
    """MODEL.md §12 `static`: the equilibrium under the current lift fraction (default 2/3),
    with the tyre carrying (1 - lambda) M_U g + M_L g."""
    g, m_u, m_l = params["gravity"], params["upper.mass"], params["lower.mass"]
    weight = (1.0 - params["lift_fraction"]) * m_u * g
    r = simulate(unzipdir, stop_time=0.5, start_values={"initial.condition": 2})
    assert r["strut.force"][0] == pytest.approx(weight, rel=1e-9)
    assert r["tire.force"][0] == pytest.approx(weight + m_l * g, rel=1e-9)
    # It stays there to the integration tolerance (the stiff top-out stop turns 1e-9 m into 0.1 N).
    assert np.allclose(r["strut.force"], weight, rtol=1e-4)
    assert np.allclose(r["tire.force"], weight + m_l * g, rtol=1e-4)
    assert np.allclose(r["upper.velocity"], 0.0, atol=1e-5)
    assert np.ptp(r["strut.stroke"]) < 1e-6


def test_landing_does_not_depend_on_the_communication_step(unzipdir, landing_metrics):
    coarse = simulate(unzipdir, output_interval=1e-2, output=["strut.force"])
    fine = simulate(unzipdir, output_interval=1e-4, output=["strut.force"])
    fine_at_coarse = fine[::100]
    assert fine_at_coarse.size == coarse.size
    assert np.allclose(fine_at_coarse["time"], coarse["time"], rtol=0, atol=1e-9)
    diff = np.max(np.abs(fine_at_coarse["strut.force"] - coarse["strut.force"]))
    assert diff < 1e-4 * landing_metrics.force_peak, f"max |dF| = {diff} N"


def test_single_stage_configuration(unzipdir, model_description):
    result = simulate(unzipdir, start_values=SINGLE_STAGE,
                      output=["strut.force", "strut.stroke", "gas.secondary_active", "energy.balance_error",
                              "strut.breakover_stroke", "strut.static_stroke"])
    assert not np.any(result["gas.secondary_active"])
    # MODEL.md §9: the single-stage strut's static stroke is 0.220 m (double stage: 0.070 m).
    assert result["strut.static_stroke"][-1] == pytest.approx(0.220, abs=2e-3)
    m = om.energy_error_max(result)
    p = om.parameters(model_description, SINGLE_STAGE)
    assert m < 1e-5 * 0.5 * p["upper.mass"] * p["initial.sink_speed"] ** 2


# --- MODEL.md §8.3: semi-prepared bump from static equilibrium, no lift --------------------------

BUMP = om.BUMP_SEMI_PREPARED
BUMP_END = BUMP["t0"] + BUMP["length"] / BUMP["speed"]
BUMP_STOP = 3.0  # MODEL.md §8.3: the run ends at 3 s; at 1.5 s the heave motion still rings.


@pytest.fixture(scope="module")
def bump(unzipdir, variables):
    table = om.bump_input(**BUMP, t_end=BUMP_STOP)
    # Outputs plus the calculated parameters (strut.static_stroke), which FMPy does not record by default.
    names = [n for n, v in variables.items() if v.causality in ("output", "calculatedParameter")]
    return simulate(unzipdir, stop_time=BUMP_STOP, input=table, output=names,
                    start_values={"initial.condition": 2, "lift_fraction": 0.0})


def test_bump_starts_in_static_equilibrium(bump, params):
    weight = params["upper.mass"] * params["gravity"]
    before = bump[bump["time"] < BUMP["t0"]]
    assert before["strut.force"][0] == pytest.approx(weight, rel=1e-9)
    assert before["strut.stroke"][0] == pytest.approx(bump["strut.static_stroke"][0], abs=1e-9)
    # ... and stays there to the integration tolerance until the bump.
    assert np.allclose(before["strut.force"], weight, rtol=1e-4)
    assert np.allclose(before["strut.stroke"], bump["strut.static_stroke"][0], rtol=0, atol=1e-6)
    assert np.allclose(before["upper.velocity"], 0.0, atol=1e-5)


def test_bump_loads_the_strut_while_the_wheel_is_on_it(bump, params):
    weight = params["upper.mass"] * params["gravity"]
    t = bump["time"]
    on = (t >= BUMP["t0"]) & (t <= BUMP_END)
    t_tire_peak = t[np.argmax(bump["tire.force"])]
    assert BUMP["t0"] <= t_tire_peak <= BUMP_END, t_tire_peak
    increment = (bump["strut.force"][on] - weight) / weight
    assert increment.max() > 0.05, increment.max()  # Delta N of MODEL.md §8.3
    # The road drove the wheel up: the strut compressed beyond its static stroke.
    assert bump["strut.stroke"][on].max() > bump["strut.static_stroke"][0] + 1e-3


def test_bump_returns_to_static_equilibrium(bump, params):
    weight = params["upper.mass"] * params["gravity"]
    t = bump["time"]
    during = bump[(t >= BUMP["t0"]) & (t <= BUMP_END + 0.5)]
    tail = bump[t >= BUMP_STOP - 0.5]
    swing_during = np.max(np.abs(during["strut.force"] - weight))
    swing_tail = np.max(np.abs(tail["strut.force"] - weight))
    assert swing_tail < 0.05 * weight, swing_tail
    assert swing_tail < 0.2 * swing_during, (swing_tail, swing_during)
    assert tail["strut.stroke"][-1] == pytest.approx(bump["strut.static_stroke"][0], abs=3e-3)
    assert np.max(np.abs(tail["upper.velocity"])) < 0.2 * np.max(np.abs(during["upper.velocity"]))
    assert tail["tire.in_contact"].all()


def test_bump_energy_balance_closes(bump, params):
    # The road does work on the gear; the residual is relative to the potential energy of the bump.
    scale = params["upper.mass"] * params["gravity"] * BUMP["height"]
    assert om.energy_error_max(bump) < 1e-5 * scale
    assert np.max(np.abs(bump["energy.road_work"])) > 1e-3 * scale  # the road did work
