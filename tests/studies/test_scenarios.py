"""Roads, grids and metrics on synthetic data (no FMU)."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from oleostrut import metrics, roads
from oleostrut.studies import cli, config, scenarios


def central(f, t, h=1e-6):
    return (f(t + h) - f(t - h)) / (2 * h)


@pytest.mark.parametrize(
    "road", [roads.BumpRoad(0.1128), roads.SteppedSine(0.05, 2.0), roads.SteppedSine(0.02, 0.5)]
)
def test_road_rate_and_acceleration_are_derivatives(road):
    t = np.linspace(0.01, 4.0, 997)
    for b in road.breakpoints(10.0):
        t = t[np.abs(t - b) > 1e-4]
    z, zd, zdd = road.profile(t)
    assert np.allclose(central(lambda x: road.profile(x)[0], t), zd, atol=1e-7)
    assert np.allclose(central(lambda x: road.profile(x)[1], t), zdd, atol=1e-5)


def test_bump_shape():
    b = roads.BumpRoad(0.0532)
    assert b.duration == pytest.approx(0.6096 / 3.0)
    z, zd, _ = b.profile(np.array([0.0, 0.2, 0.2 + b.duration / 2, 0.2 + b.duration, 2.0]))
    assert z == pytest.approx([0.0, 0.0, 0.0532, 0.0, 0.0], abs=1e-15)
    assert zd == pytest.approx([0.0] * 5, abs=1e-12)
    assert b.breakpoints(3.0) == pytest.approx([0.2, 0.2 + b.duration])


def test_sine_ramp():
    s = roads.SteppedSine(0.05, 2.0)
    assert s.ramp_time == pytest.approx(2.5)
    t = np.linspace(s.ramp_time, s.ramp_time + 3, 3001)
    z, _, _ = s.profile(t)
    assert np.max(np.abs(z)) == pytest.approx(0.05, rel=1e-4)
    z0, zd0, zdd0 = s.profile(np.array([0.0]))
    assert (z0[0], zd0[0], zdd0[0]) == (0.0, 0.0, 0.0)
    # r and r' are continuous at T_r (only r'' jumps: a breakpoint).
    z, zd, _ = s.profile(np.array([s.ramp_time - 1e-9, s.ramp_time]))
    assert z[0] == pytest.approx(z[1], abs=1e-9) and zd[0] == pytest.approx(zd[1], abs=1e-7)


@pytest.mark.parametrize(
    "f, n", [(0.5, 25), (1.0, 25), (1.6, 25), (1.7, 26), (2.0, 30), (3.0, 45), (20.0, 300)]
)
def test_settling_periods(f, n):
    assert config.SineSettings.settling_periods(f) == n


def test_case_grid_has_breakpoints_and_ends():
    case = scenarios.bump_cases(["double"], {})[1]
    t = case.grid()
    assert t[0] == 0.0 and t[-1] == pytest.approx(3.0)
    for b in case.road.breakpoints(case.stop_time):
        assert np.min(np.abs(t - b)) == 0.0
    assert np.min(np.diff(t)) > 1e-6 * case.step
    sine = scenarios.sine_case("single", 0.02, 3.0, {})
    t = sine.grid()
    assert np.allclose(np.diff(t), 1 / (3.0 * 400))  # the ramp end is a grid point already
    assert t[-1] == pytest.approx((45 + 5) / 3.0)


def test_grids_cover_the_required_frequencies():
    assert set(config.SINE_REQUIRED) <= set(config.FULL.sine.frequencies)
    assert config.FULL.sine.amplitudes == (0.02, 0.05)
    assert all(
        1 / (f * config.FULL.sine.steps_per_period) <= 1 / (200 * f) for f in config.SINE_DENSE
    )


def test_efficiency_of_ideal_curves():
    """eta = 1 for a square-wave force, 1/2 for a linear spring (triangle)."""
    t = np.linspace(0.0, 0.2, 2001)
    s = 0.3 * np.sin(0.5 * math.pi * t / 0.2)
    sd = np.gradient(s, t)
    p = {
        "upper.mass": 1000.0,
        "gravity": 10.0,
        "lift_fraction": 1.0,
        "initial.sink_speed": 3.0,
        "strut.stroke_max": 0.3,
    }

    def data(force):
        d = np.zeros(
            t.size,
            dtype=[
                (n, float)
                for n in (
                    "time",
                    "strut.stroke",
                    "strut.stroke_rate",
                    "strut.force",
                    "upper.acceleration",
                    "upper.position",
                    "tire.force",
                    "energy.balance_error",
                )
            ]
            + [("gas.secondary_active", bool)],
        )
        d["time"], d["strut.stroke"], d["strut.stroke_rate"], d["strut.force"] = t, s, sd, force
        d["upper.acceleration"] = force / 1000.0
        return d

    sq = metrics.landing_metrics(data(np.full(t.size, 5e4)), p)
    assert sq["efficiency"] == pytest.approx(1.0, rel=1e-4)
    assert sq["ratio"] == pytest.approx(50.0 * 0.3 / 9.0)
    lin = metrics.landing_metrics(data(1e5 * s), p)
    assert lin["efficiency"] == pytest.approx(0.5, rel=1e-4)


def test_transmissibility_of_a_sinusoid():
    f, z, n_s = 2.0, 0.02, 30
    t = np.arange(0, (n_s + 5) / f + 1e-12, 1 / (f * 400))
    y = -0.1 + 1.7 * z * np.sin(2 * math.pi * f * t + 0.3)
    d = np.zeros(
        t.size,
        dtype=[
            ("time", float),
            ("upper.position", float),
            ("strut.stroke", float),
            ("strut.force", float),
            ("tire.in_contact", bool),
            ("gas.secondary_active", bool),
        ],
    )
    d["time"], d["upper.position"], d["tire.in_contact"] = t, y, True
    m = metrics.transmissibility(d, z, f, n_s)
    assert m["T"] == pytest.approx(1.7, rel=1e-4)
    assert abs(m["settling_change"]) < 1e-4
    assert m["period_ptp_spread"] < 1e-4
    assert not m["wheel_hop"]


def test_oscillation_frequency_and_damping():
    t = np.arange(0, 6, 1e-3)
    zeta, fn = 0.01, 1.45
    wd = 2 * math.pi * fn * math.sqrt(1 - zeta**2)
    y = 0.3 + 1e-3 * np.exp(-zeta * 2 * math.pi * fn * t) * np.cos(wd * t)
    m = metrics.oscillation_frequency(t, y)
    assert m["frequency"] == pytest.approx(wd / (2 * math.pi), rel=2e-4)
    assert m["damping_ratio"] == pytest.approx(zeta, rel=0.02)


def test_cli_overrides_parse():
    assert cli._override("gas.primary.pressure=4e6") == (None, "gas.primary.pressure", 4e6)
    assert cli._override("double:gas.secondary.pressure=9e6") == (
        "double",
        "gas.secondary.pressure",
        9e6,
    )
    for bad in ("nothing", "=3", "triple:x=1", "a=b"):
        with pytest.raises(argparse.ArgumentTypeError):
            cli._override(bad)
    args = cli.parser().parse_args(
        [
            "--studies",
            "landing,bump",
            "--configs",
            "double",
            "--quick",
            "--set",
            "gas.primary.pressure=4e6",
            "--set",
            "single:friction.force=0",
        ]
    )
    assert args.studies == ["landing", "bump"] and args.configs == ["double"] and args.quick
    assert len(args.overrides) == 2


def test_step_road():
    step = roads.StepRoad(0.05, t0=0.3)
    z, zd, zdd = step.profile(np.array([0.0, 0.2999, 0.3, 1.0]))
    assert list(z) == [0.0, 0.0, 0.05, 0.05] and not zd.any() and not zdd.any()
    assert step.breakpoints(1.0) == [0.3] and step.breakpoints(0.2) == []
    assert step.at(0.5) == (0.05, 0.0)


def test_input_table_has_the_breakpoints():
    bump = roads.SEMI_PREPARED
    table = roads.input_table(bump, t_end=1.0)
    for b in bump.breakpoints(1.0):
        assert np.min(np.abs(table["time"] - b)) == 0.0
    assert np.min(np.diff(table["time"])) > 1e-12
    z, zd, _ = bump.profile(table["time"])
    assert np.array_equal(table["road.height"], z) and np.array_equal(table["road.rate"], zd)
    assert table["road.height"].max() == pytest.approx(bump.height, rel=1e-4)
