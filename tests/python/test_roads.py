"""The road profiles of python/oleostrut/roads.py against their closed forms (docs/oleostrut.md
§8.3, §8.4): the bump's height, slope and curvature at the points where the cosine is known, the
rate and acceleration as the time derivatives of the height (central differences), the
right-sided breakpoints, and the FMPy input table. Pure Python: no FMU (the Python mutation run,
scripts/mutmut.sh, uses these tests)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oleostrut import roads


def close(name, got, want, tol):
    """Assert |got - want| <= tol, printing the values and the bound."""
    got, want = float(got), float(want)
    assert abs(got - want) <= tol, (
        f"{name}: got {got!r}, want {want!r}, |diff| {abs(got - want):.3e} > {tol:.1e}"
    )


def derivative(road, t, h=1e-6):
    """Central differences of (height, rate) at the times t (away from breakpoints)."""
    zp, zdp, _ = road.profile(t + h)
    zm, zdm, _ = road.profile(t - h)
    return (zp - zm) / (2 * h), (zdp - zdm) / (2 * h)


def test_flat_road_is_zero_everywhere_with_no_breakpoints():
    road = roads.Road()
    t = np.array([-1.0, 0.0, 0.3, 7.0])
    z, zd, zdd = road.profile(t)
    for name, x in (("z", z), ("zdot", zd), ("zddot", zdd)):
        assert x.shape == t.shape and np.all(x == 0.0), (
            f"flat {name} = {x}, want zeros of {t.shape}"
        )
    # The three arrays are distinct objects (a master may write into one).
    z[0] = 1.0
    assert zd[0] == 0.0 and zdd[0] == 0.0, f"flat profile arrays share memory: {zd}, {zdd}"
    assert road.breakpoints(10.0) == [], f"flat breakpoints {road.breakpoints(10.0)}"
    at = road.at(0.5)
    assert at == (0.0, 0.0) and all(type(x) is float for x in at), f"flat at(0.5) = {at!r}"
    assert road.label == "flat", road.label


def test_bump_heights_are_the_mil_a_8863c_values():
    want = {"paved": 0.0005, "semi-prepared": 0.0532, "unprepared": 0.1128}
    assert roads.BUMP_HEIGHTS == want, f"{roads.BUMP_HEIGHTS} != {want}"
    assert roads.SEMI_PREPARED.height == 0.0532, roads.SEMI_PREPARED
    b = roads.BumpRoad(0.1)
    assert (b.length, b.speed, b.t0, b.label) == (0.6096, 3.0, 0.2, "bump"), b


def test_bump_geometry_at_known_phases():
    """1 - cos bump of height H, length L, speed V from t0: duration L/V; at the quarter, half
    and three-quarter points z = H/2, H, H/2; the largest rate H pi V / L at the quarter point,
    the curvature +-2 H (pi V / L)^2 at the ends and the crest."""
    h, length, v, t0 = 0.08, 0.5, 2.5, 0.3
    b = roads.BumpRoad(h, length=length, speed=v, t0=t0)
    d = length / v
    close("duration", b.duration, d, 1e-15)
    w = 2 * math.pi * v / length
    t = t0 + d * np.array([0.0, 0.25, 0.5, 0.75])
    z, zd, zdd = b.profile(t)
    for k, (zk, want) in enumerate(zip(z, [0.0, h / 2, h, h / 2], strict=True)):
        close(f"z at phase {k}/4", zk, want, 1e-15)
    close("zdot at the start", zd[0], 0.0, 1e-15)
    close("zdot at the quarter", zd[1], h * math.pi * v / length, 1e-12)
    close("zdot at the crest", zd[2], 0.0, 1e-12)
    close("zdot at three quarters", zd[3], -h * math.pi * v / length, 1e-12)
    close("zddot at the start", zdd[0], 0.5 * h * w * w, 1e-12)
    close("zddot at the crest", zdd[2], -0.5 * h * w * w, 1e-12)
    close("zddot at the quarter", zdd[1], 0.0, 1e-10)


def test_bump_rate_and_acceleration_are_derivatives_of_the_height():
    b = roads.BumpRoad(0.1128, t0=0.1)
    t = np.linspace(0.1 + 0.01, 0.1 + b.duration - 0.01, 37)
    z, zd, zdd = b.profile(t)
    dz, dzd = derivative(b, t)
    err_rate = np.max(np.abs(dz - zd))
    err_acc = np.max(np.abs(dzd - zdd))
    assert err_rate < 1e-6, f"max |dz/dt - zdot| = {err_rate:.3e} (bound 1e-6, peak {zd.max():.3f})"
    assert err_acc < 1e-4, (
        f"max |dzdot/dt - zddot| = {err_acc:.3e} (bound 1e-4, peak {zdd.max():.2f})"
    )


def test_bump_is_flat_outside_and_right_sided_at_its_ends():
    b = roads.BumpRoad(0.05, t0=0.2)
    end = 0.2 + b.duration
    t = np.array([0.0, np.nextafter(0.2, 0.0), 0.2, np.nextafter(end, 0.0), end, end + 1.0])
    z, zd, zdd = b.profile(t)
    on = np.array([False, False, True, True, False, False])
    for name, x in (("z", z), ("zdot", zd)):
        assert np.all(x[~on] == 0.0), f"bump {name} outside [t0, t0 + L/V): {x}"
    # Right-sided: the curvature jumps to +2H(pi V/L)^2 at t0 and back to 0 at the end.
    w = 2 * math.pi * b.speed / b.length
    close("zddot at t0", zdd[2], 0.5 * 0.05 * w * w, 1e-9)
    close("zddot just before t0", zdd[1], 0.0, 0.0)
    close("zddot at the end", zdd[4], 0.0, 0.0)
    close("zddot just before the end", zdd[3], 0.5 * 0.05 * w * w, 1e-6)
    close("z just before the end", z[3], 0.0, 1e-12)
    assert b.breakpoints(1.0) == [0.2, end], f"bump breakpoints {b.breakpoints(1.0)}"
    assert b.breakpoints(end) == [0.2], f"breakpoints before the end: {b.breakpoints(end)}"
    assert b.breakpoints(0.2) == [], f"breakpoints up to t0: {b.breakpoints(0.2)}"
    assert roads.BumpRoad(0.05, t0=0.0).breakpoints(1.0) == [b.duration], "t0 = 0 is no breakpoint"
    at = b.at(0.2 + b.duration / 2)
    close("at(): height at the crest", at[0], 0.05, 1e-15)
    assert all(type(x) is float for x in at), f"at() = {at!r}"


def test_stepped_sine_ramp_and_steady_state():
    """z = Z r(t) sin(2 pi f t): r = 1/2 at half the ramp, 1 after it; the ramp lasts N/f."""
    amp, f = 0.01, 4.0
    s = roads.SteppedSine(amp, f, ramp_periods=2.0)
    assert s.label == "sine" and roads.SteppedSine(amp, f).ramp_periods == 5.0, s
    close("ramp time", s.ramp_time, 0.5, 1e-15)
    # At t = T_r/2 = 1/4 s: r = 1/2, sin(2 pi) = 0 ... use t = T_r/2 + 1/(4f) instead.
    t = np.array([0.25 + 1 / 16, 0.5 + 1 / 16, 3.0 + 1 / 16])
    z, zd, zdd = s.profile(t)
    r_mid = 0.5 * (1 - math.cos(math.pi * t[0] / 0.5))
    close("z on the ramp", z[0], amp * r_mid, 1e-15)
    close("z after the ramp (a crest)", z[1], amp, 1e-15)
    close("z in steady state (a crest)", z[2], amp, 1e-15)
    close("zdot at a steady crest", zd[2], 0.0, 1e-12)
    close("zddot at a steady crest", zdd[2], -amp * (2 * math.pi * f) ** 2, 1e-10)
    assert s.breakpoints(1.0) == [0.5], s.breakpoints(1.0)
    assert s.breakpoints(0.5) == [], s.breakpoints(0.5)
    close("z at t = 0", s.profile(np.array([0.0]))[0][0], 0.0, 0.0)


def test_stepped_sine_rate_and_acceleration_are_derivatives_of_the_height():
    s = roads.SteppedSine(0.02, 3.0, ramp_periods=5.0)
    t = np.concatenate([np.linspace(0.01, s.ramp_time - 0.01, 41), np.linspace(2.0, 3.0, 11)])
    z, zd, zdd = s.profile(t)
    dz, dzd = derivative(s, t)
    err_rate = np.max(np.abs(dz - zd))
    err_acc = np.max(np.abs(dzd - zdd))
    assert err_rate < 1e-7, f"max |dz/dt - zdot| = {err_rate:.3e} (bound 1e-7)"
    assert err_acc < 1e-4, f"max |dzdot/dt - zddot| = {err_acc:.3e} (bound 1e-4)"


def test_step_road():
    r = roads.StepRoad(0.04, t0=0.3)
    assert r.label == "step" and roads.StepRoad(0.1).t0 == 0.2, r
    t = np.array([0.0, np.nextafter(0.3, 0.0), 0.3, 5.0])
    z, zd, zdd = r.profile(t)
    assert list(z) == [0.0, 0.0, 0.04, 0.04], f"step heights {z}"
    assert np.all(zd == 0.0) and np.all(zdd == 0.0), f"step rate {zd}, acceleration {zdd}"
    assert r.breakpoints(1.0) == [0.3] and r.breakpoints(0.3) == [], r.breakpoints(1.0)
    assert roads.StepRoad(0.04, t0=0.0).breakpoints(1.0) == [], "t0 = 0 is no breakpoint"


@pytest.mark.parametrize("dt", [1e-3, 0.003])
def test_input_table_samples_the_road_with_its_breakpoints(dt):
    b = roads.BumpRoad(0.0532, t0=0.2005)
    t_end = 0.5
    table = roads.input_table(b, t_end, dt)
    assert table.dtype.names == ("time", "road.height", "road.rate"), table.dtype.names
    t = table["time"]
    close("first time", t[0], 0.0, 0.0)
    close("last time", t[-1], dt * round(t_end / dt), 1e-12)
    assert np.all(np.diff(t) > 1e-12), (
        f"times not strictly increasing: min step {np.diff(t).min():.3e}"
    )
    for bp in b.breakpoints(t_end):
        assert np.any(t == bp), f"breakpoint {bp} missing from the table"
    z, zd, _ = b.profile(t)
    assert np.array_equal(table["road.height"], z) and np.array_equal(table["road.rate"], zd)
    grid = np.arange(0.0, t_end + 0.5 * dt, dt)
    assert t.size == grid.size + len(b.breakpoints(t_end)), f"{t.size} samples, grid {grid.size}"


def test_input_table_drops_near_duplicate_breakpoints_and_keeps_one_past_the_end():
    # A breakpoint 1e-13 s after a grid point is dropped (FMPy would see an event there); one
    # in (t_end, t_end + dt) is kept so that the last interval is not interpolated across it.
    r = roads.StepRoad(0.01, t0=0.1 + 1e-13)
    t = roads.input_table(r, 0.2, 1e-2)["time"]
    assert t.size == 21, f"{t.size} samples: {t}"
    r2 = roads.StepRoad(0.01, t0=0.205)
    t2 = roads.input_table(r2, 0.2, 1e-2)["time"]
    assert t2.size == 22 and t2[-1] == 0.205, f"{t2.size} samples, last {t2[-1]}"


def test_profiles_are_arrays_of_the_times_shape_and_right_sided_at_the_ramp_end():
    t = np.array([0.0, 0.1, 0.25])
    for road in (roads.StepRoad(0.01, t0=0.1), roads.BumpRoad(0.02, t0=0.05)):
        for k, x in enumerate(road.profile(t)):
            assert np.shape(x) == t.shape and x.dtype == float, f"{road.label} column {k}: {x!r}"
    # 2.25 ramp periods: sin(w T_r) = 1 there, so the ramp's curvature would show.
    s = roads.SteppedSine(0.01, 2.0, ramp_periods=2.25)
    _, _, zdd = s.profile(np.array([s.ramp_time]))
    w = 2 * math.pi * 2.0
    # At T_r the ramp is over (right-sided): zddot = -Z w^2 sin(w T_r), no ramp curvature.
    close("zddot at the end of the ramp", zdd[0], -0.01 * w * w * math.sin(w * s.ramp_time), 1e-9)


def test_input_table_default_step_is_one_millisecond():
    t = roads.input_table(roads.Road(), 0.01)["time"]
    assert t.size == 11 and np.allclose(np.diff(t), 1e-3, rtol=0, atol=1e-15), f"times {t}"
