"""The figures of python/oleostrut/metrics.py on series whose figures are known in closed form:
a half-sine force on a (1 - cos) stroke (absorbed energy F0 S pi/4, efficiency pi/4), a damped
sine (frequency and damping ratio), a polytropic compression (break-over stroke), the two-stage
gas law written here independently (static stroke and stiffness of docs/oleostrut.md §4, §8.1),
the 2-DOF eigenvalue problem (heave frequency). Pure Python: no FMU (the Python mutation run,
scripts/mutmut.sh, uses these tests)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oleostrut import metrics


def close(name, got, want, rel=0.0, abs_=0.0):
    """Assert |got - want| <= max(rel |want|, abs_), printing the values and the bound."""
    got, want = float(got), float(want)
    bound = max(rel * abs(want), abs_)
    assert abs(got - want) <= bound, (
        f"{name}: got {got!r}, want {want!r}, |diff| {abs(got - want):.3e} > bound {bound:.3e}"
    )


def table(columns: dict) -> np.ndarray:
    """A structured array like a simulate_fmu result."""
    n = len(next(iter(columns.values())))
    dtype = [(k, bool if np.asarray(v).dtype == bool else float) for k, v in columns.items()]
    out = np.zeros(n, dtype=dtype)
    for k, v in columns.items():
        out[k] = v
    return out


def test_trapezoid_is_exact_for_a_linear_function_and_second_order_for_a_sine():
    x = np.array([0.0, 0.5, 2.0, 3.0])
    close("int of 2x + 1 on [0, 3]", metrics.trapezoid(2 * x + 1, x), 12.0, abs_=1e-14)
    x = np.linspace(0.0, math.pi, 201)
    # Trapezoidal error of int sin on [0, pi]: -(pi h^2 / 12) * mean(-sin'') ~ -h^2 pi/12 * 2/pi.
    h = x[1] - x[0]
    close("int of sin on [0, pi]", metrics.trapezoid(np.sin(x), x), 2.0 - h * h / 6, abs_=1e-9)
    assert isinstance(metrics.trapezoid([1, 1], [0, 1]), float)


# -- §8.2 landing on an analytic compression ------------------------------------------------------

T, S, F0, A0, Y, N = 0.1, 0.2, 9.0e4, 25.0, 0.23, 4001
PARAMS = {
    "upper.mass": 3500.0,
    "gravity": 9.81,
    "lift_fraction": 2.0 / 3.0,
    "initial.sink_speed": 3.0,
    "strut.stroke_max": 0.3,
}


def landing(secondary_at=None):
    """First compression on [0, T]: s = S (1 - cos(pi t/T))/2, ds/dt its derivative, F = F0
    sin(pi t/T), a = A0 sin, y_U = -Y (1 - cos)/2; then a rebound on (T, 2T] with a force, an
    acceleration and a tyre force three times larger (outside the first compression)."""
    t = np.linspace(0.0, 2 * T, N)
    ph = math.pi * t / T
    first = t <= T
    boost = np.where(first, 1.0, 3.0)
    return table(
        {
            "time": t,
            "strut.stroke": S * 0.5 * (1 - np.cos(ph)),
            "strut.stroke_rate": S * 0.5 * math.pi / T * np.sin(ph),
            "strut.force": F0 * np.abs(np.sin(ph)) * boost,
            "upper.acceleration": A0 * np.abs(np.sin(ph)) * boost,
            "upper.position": -Y * 0.5 * (1 - np.cos(ph)),
            "tire.force": 1.1 * F0 * np.abs(np.sin(ph)) * boost,
            "gas.secondary_active": (t >= secondary_at) if secondary_at is not None else t < 0,
            "energy.balance_error": np.where(first, 1e-3 * np.sin(ph), -7e-3 * np.sin(ph) ** 2),
        }
    )


def test_landing_metrics_of_a_half_sine_compression():
    data = landing(secondary_at=1.5 * T)  # opens in the rebound only
    m = metrics.landing_metrics(data, PARAMS)
    m_u, g, lam, v0 = 3500.0, 9.81, 2.0 / 3.0, 3.0
    e_kin = 0.5 * m_u * v0**2
    assert metrics.first_compression(data) == (N - 1) // 2, metrics.first_compression(data)
    close("t_pk", m["t_pk"], T, abs_=1e-15)
    close("stroke_peak", m["stroke_peak"], S, rel=1e-15)
    close("stroke_peak_rel", m["stroke_peak_rel"], S / 0.3, rel=1e-15)
    close("force_peak", m["force_peak"], F0, rel=1e-6)
    close("load_factor_peak", m["load_factor_peak"], F0 / (m_u * g), rel=1e-6)
    close("accel_peak", m["accel_peak"], A0, rel=1e-6)
    close("tire_force_peak", m["tire_force_peak"], 1.1 * F0, rel=1e-6)
    # int_0^T F ds/dt dt = F0 S (pi / 2T) int sin^2 = F0 S pi / 4; trapezoid error ~ 1e-7.
    close("absorbed_energy", m["absorbed_energy"], F0 * S * math.pi / 4, rel=1e-6)
    close("efficiency", m["efficiency"], math.pi / 4, rel=1e-6)
    close("kinetic_energy", m["kinetic_energy"], e_kin, rel=1e-15)
    close("ratio a s / v0^2", m["ratio"], A0 * S / v0**2, rel=1e-6)
    e_in = e_kin + (1 - lam) * m_u * g * Y
    close("ratio_with_potential", m["ratio_with_potential"], m_u * A0 * S / (2 * e_in), rel=1e-6)
    close("ratio_force", m["ratio_force"], F0 * S / (2 * e_kin), rel=1e-6)
    close("lift_fraction", m["lift_fraction"], lam, abs_=0.0)
    assert m["secondary_opened"] is False, "the secondary opened after t_pk only"
    # The largest |error| is in the rebound (negative there): the whole run counts.
    close("energy_error_max", m["energy_error_max"], 7e-3, rel=1e-6)
    assert (
        metrics.landing_metrics(landing(secondary_at=0.5 * T), PARAMS)["secondary_opened"] is True
    )


def test_format_landing_prints_the_figures_in_their_units():
    m = metrics.landing_metrics(landing(), PARAMS)
    lines = metrics.format_landing(m).split("\n")
    want = [
        f"first compression ends at t_pk  {T:10.4f} s",
        f"peak strut force F_pk           {F0 / 1e3:10.2f} kN",
        f"peak stroke s_pk                {S * 1e3:10.2f} mm",
        f"peak load factor N_pk           {F0 / (3500 * 9.81):10.3f}",
        f"peak deceleration a_pk          {A0:10.2f} m/s2",
    ]
    assert lines[:5] == want, f"{lines[:5]} != {want}"
    assert len(lines) == 10, lines
    assert (
        lines[5]
        == f"ratio a_pk s_pk / v0^2          {m['ratio']:10.4f}   (paper eq. 8, E_in = M_U v0^2/2)"
    )
    assert lines[6] == f"  with potential energy in E_in {m['ratio_with_potential']:10.4f}", lines[
        6
    ]
    assert lines[7] == f"  with F_pk for M_U a_pk        {m['ratio_force']:10.4f}", lines[7]
    assert lines[8] == f"absorber efficiency             {math.pi / 4:10.4f}", lines[8]
    e = m["energy_error_max"]
    assert lines[9] == (
        f"energy balance error (max |.|)  {e:10.3e} J = {e / m['kinetic_energy']:.2e} of M_U v0^2/2"
    ), lines[9]


def test_write_csv_round_trips(tmp_path):
    data = landing()[:50]
    path = tmp_path / "r.csv"
    metrics.write_csv(path, data)
    text = path.read_text().splitlines()
    assert text[0] == ",".join(data.dtype.names), text[0]
    back = np.loadtxt(path, delimiter=",", skiprows=1)
    assert back.shape == (50, len(data.dtype.names)), back.shape
    for j, name in enumerate(data.dtype.names):
        err = np.max(np.abs(back[:, j] - data[name].astype(float)))
        bound = 1e-9 * max(1.0, np.max(np.abs(data[name].astype(float))))
        assert err <= bound, f"{name}: round-trip error {err:.3e} > {bound:.3e}"


# -- §8.3 bump -------------------------------------------------------------------------------------


def bump(off_from=0.6, off_to=0.7):
    t = np.linspace(0.0, 1.0, 1001)
    w = 3500.0 * 9.81
    off = ((t >= off_from) & (t < off_to)) | ((t >= 0.05) & (t < 0.08))
    return table(
        {
            "time": t,
            "strut.force": w * (1 + 0.5 * np.sin(2 * math.pi * t)),
            "strut.stroke": 0.12 + 0.02 * np.sin(2 * math.pi * t) + 0.01 * t,
            "tire.force": 4e4 * (1 + 0.8 * np.cos(2 * math.pi * t)),
            "tire.in_contact": ~off,
            "gas.secondary_active": t > 2.0,
            "energy.balance_error": -2e-4 * np.sin(2 * math.pi * t),
        }
    )


def test_bump_metrics_of_a_sine_load():
    m = metrics.bump_metrics(bump(), PARAMS, t0=0.2)
    close("delta_n_max", m["delta_n_max"], 0.5, abs_=1e-12)
    close("delta_n_min", m["delta_n_min"], -0.5, abs_=1e-12)
    close("t_delta_n_max", m["t_delta_n_max"], 0.25, abs_=1e-12)
    close("stroke_static (first sample)", m["stroke_static"], 0.12, abs_=1e-15)
    s = 0.12 + 0.02 * np.sin(2 * math.pi * np.linspace(0, 1, 1001)) + 0.01 * np.linspace(0, 1, 1001)
    close("stroke_min", m["stroke_min"], s.min(), abs_=1e-15)
    close("stroke_max", m["stroke_max"], s.max(), abs_=1e-15)
    close("stroke_range", m["stroke_range"], s.max() - s.min(), abs_=1e-15)
    close("force_peak", m["force_peak"], 1.5 * 3500 * 9.81, rel=1e-12)
    close("tire_force_peak", m["tire_force_peak"], 1.8 * 4e4, rel=1e-12)
    close("tire_force_min", m["tire_force_min"], 0.2 * 4e4, rel=1e-9)
    assert m["lift_off"] is True, m
    close("lift_off_time (the one after t0)", m["lift_off_time"], 0.6, abs_=1e-12)
    # 100 samples of 1 ms off after t0 (the 30 before t0 do not count).
    close("airborne_duration", m["airborne_duration"], 0.1, abs_=1e-12)
    assert m["secondary_opened"] is False, m
    close("energy_error_max", m["energy_error_max"], 2e-4, rel=1e-6)


def test_bump_metrics_without_lift_off_after_t0():
    m = metrics.bump_metrics(bump(off_from=2.0, off_to=3.0), PARAMS, t0=0.2)
    assert m["lift_off"] is False and m["lift_off_time"] is None, m
    close("airborne_duration", m["airborne_duration"], 0.0, abs_=0.0)
    data = bump()
    data["gas.secondary_active"][500] = True
    assert metrics.bump_metrics(data, PARAMS, t0=0.2)["secondary_opened"] is True


# -- §8.4 transmissibility -------------------------------------------------------------------------


def sine_response(amplitudes, f=2.0, settle=10, periods=5, y0=-0.15):
    """y_U = y0 + a_k sin(2 pi f t) with amplitude a_k over forcing period k."""
    t = np.linspace(0.0, (settle + periods + 1) / f, 20 * (settle + periods + 1) * 40 + 1)
    k = np.minimum((t * f).astype(int), len(amplitudes) - 1)
    a = np.asarray(amplitudes)[k]
    y = y0 + a * np.sin(2 * math.pi * f * t)
    return table(
        {
            "time": t,
            "upper.position": y,
            "strut.stroke": 0.1 - 0.5 * (y - y0),
            "strut.force": 3e4 + 1e5 * (y - y0),
            "tire.in_contact": ~((t > settle / f + 0.1) & (t < settle / f + 0.11)),
            "gas.secondary_active": t > (settle + 2.5) / f,
        }
    )


def test_sine_windows():
    ev, prev = metrics.sine_windows(4.0, 20)
    assert ev == (5.0, 6.25) and prev == (3.75, 5.0), (ev, prev)
    ev, prev = metrics.sine_windows(2.0, 10, window_periods=3)
    assert ev == (5.0, 6.5) and prev == (3.5, 5.0), (ev, prev)


def test_transmissibility_of_a_known_response():
    """Amplitude 0.004 before the window and 0.006 in it, on a road of amplitude Z = 0.01:
    T = 0.6, T_previous = 0.4, settling change 0.5; steady: equal peak-to-peak per period."""
    z = 0.01
    amps = [0.004] * 10 + [0.006] * 6
    data = sine_response(amps)
    r = metrics.transmissibility(data, z, 2.0, 10)
    close("T", r["T"], 0.6, rel=1e-6)
    close("T_previous", r["T_previous"], 0.4, rel=1e-6)
    close("settling_change", r["settling_change"], 0.5, rel=1e-5)
    close("period_ptp_spread", r["period_ptp_spread"], 0.0, abs_=1e-9)
    close("stroke_mean", r["stroke_mean"], 0.1, abs_=1e-5)
    close("stroke_min", r["stroke_min"], 0.1 - 0.003, abs_=1e-9)
    close("stroke_max", r["stroke_max"], 0.1 + 0.003, abs_=1e-9)
    close("force_peak", r["force_peak"], 3e4 + 1e5 * 0.006, rel=1e-9)
    assert r["wheel_hop"] is True, r
    close("secondary_fraction (half the window)", r["secondary_fraction"], 0.5, abs_=2e-3)
    assert (r["amplitude"], r["frequency"], r["settling_periods"]) == (z, 2.0, 10), r


def test_transmissibility_sees_a_period_two_response():
    amps = [0.005] * 10 + [0.006, 0.003] * 3
    r = metrics.transmissibility(sine_response(amps), 0.01, 2.0, 10)
    close("period_ptp_spread (0.006 vs 0.003)", r["period_ptp_spread"], 0.5, rel=1e-6)
    close("T (largest period)", r["T"], 0.6, rel=1e-6)
    assert r["wheel_hop"] is True
    flat = sine_response([0.0] * 16)
    flat["tire.in_contact"] = True
    r0 = metrics.transmissibility(flat, 0.01, 2.0, 10)
    assert r0["period_ptp_spread"] == 0.0 and r0["wheel_hop"] is False, r0
    assert math.isnan(r0["settling_change"]), r0["settling_change"]


def test_transmissibility_peak_takes_the_largest_t():
    rows = [{"T": 1.2, "frequency": 1.0}, {"T": 2.5, "frequency": 1.5}, {"T": 0.7, "frequency": 3}]
    assert metrics.transmissibility_peak(rows) == {"T_peak": 2.5, "f_peak": 1.5}


# -- closed-form checks ----------------------------------------------------------------------------


def test_oscillation_frequency_and_damping_of_a_damped_sine():
    """y = e^(-zeta w t) sin(w_d t), w_d = w sqrt(1 - zeta^2): frequency w_d / 2 pi, damping
    ratio zeta (log decrement of successive maxima)."""
    zeta, fn = 0.03, 2.0
    w = 2 * math.pi * fn
    wd = w * math.sqrt(1 - zeta**2)
    t = np.linspace(0.0, 6.0, 60001)
    y = 0.01 + np.exp(-zeta * w * t) * np.sin(wd * t)
    r = metrics.oscillation_frequency(t, y, t_start=0.5)
    close("frequency", r["frequency"], wd / (2 * math.pi), rel=2e-3)
    close("damping_ratio (mean-removal bias ~4 %)", r["damping_ratio"], zeta, rel=5e-2)
    assert r["periods"] in (9, 10), r  # 11 periods in [0.5, 6] s, 10 or 11 crossings
    assert 0 < r["period_spread"] < 2e-3, r
    undamped = metrics.oscillation_frequency(t, np.sin(w * t), t_start=0.0)
    close("undamped frequency", undamped["frequency"], fn, rel=1e-6)
    close("undamped spread", undamped["period_spread"], 0.0, abs_=1e-5)
    close("undamped damping ratio", undamped["damping_ratio"], 0.0, abs_=1e-5)
    # Three upward crossings (near 0.008, 0.508, 1.008 s) but two maxima: no damping ratio.
    short = metrics.oscillation_frequency(t[:10500], np.sin(w * t[:10500] - 0.1))
    assert short["periods"] == 2 and math.isnan(short["damping_ratio"]), short
    with pytest.raises(ValueError, match="^fewer than two periods in the oscillation$"):
        metrics.oscillation_frequency(t, np.sin(w * t), t_start=5.3)


def test_secant_stiffness_of_a_symmetric_oscillation():
    s = 0.1 + 0.002 * np.sin(np.linspace(0, 4 * math.pi, 400))
    k0, c = 2.0e6, 3.0e7
    f = 1e4 + k0 * (s - 0.1) + c * (s - 0.1) ** 2
    close("secant stiffness", metrics.secant_stiffness(s, f), k0, rel=1e-9)


def polytropic(v10, p10, area, n, s):
    return p10 * (v10 / (v10 - area * s)) ** n


def test_breakover_from_landing_finds_where_the_pressure_reaches_p20():
    v10, p10, p20, area, n = 1.2e-3, 2.0e6, 6.0e6, 5.0e-3, 1.1
    s_b = v10 / area * (1 - (p10 / p20) ** (1 / n))
    s = np.linspace(0.0, 0.2, 401)
    p = polytropic(v10, p10, area, n, s)
    data = table({"strut.stroke": s, "gas.pressure": p, "gas.secondary_active": s > s_b})
    close("break-over stroke", metrics.breakover_from_landing(data, p20), s_b, abs_=1e-7)
    # The pressure of the stroke found is p20 (independent of the s_b formula above).
    close(
        "p(s_b)",
        polytropic(v10, p10, area, n, metrics.breakover_from_landing(data, p20)),
        p20,
        rel=1e-6,
    )
    with pytest.raises(ValueError, match="^the secondary stage never opened$"):
        metrics.breakover_from_landing(
            table({"strut.stroke": s, "gas.pressure": p, "gas.secondary_active": s > 1}), p20
        )
    with pytest.raises(ValueError, match="^too few stage-1 samples before break-over$"):
        metrics.breakover_from_landing(
            table({"strut.stroke": s, "gas.pressure": p, "gas.secondary_active": s > 0.0009}), p20
        )
    three = table({"strut.stroke": s, "gas.pressure": p, "gas.secondary_active": s > 0.0011})
    # Exactly three stage-1 samples are enough (no ValueError), whatever the fit gives there.
    assert np.isfinite(metrics.breakover_from_landing(three, p20)), "three stage-1 samples"


GAS = {
    "gas.polytropic_exponent": 1.1,
    "ambient_pressure": 101325.0,
    "strut.area_pneumatic": 5.026548245743669e-3,
    "gas.primary.volume": 1.5e-3,
    "gas.primary.pressure": 1.5e6,
    "gas.secondary.volume": 1.0e-3,
    "gas.secondary.pressure": 5.0e6,
    "upper.mass": 3500.0,
    "lower.mass": 60.0,
    "gravity": 9.81,
    "tire.stiffness": 1.2e6,
}


def gas_force(p, s):
    """Gas force (p - p_a) A of the two-stage law, written here from docs/oleostrut.md §4: one
    chamber until its pressure reaches the secondary pre-charge, then both at a common pressure
    with p^(1/n) (V_1 + V_2) = p10^(1/n) V10 + p20^(1/n) V20, V_1 + V_2 = V10 + V20 - A s."""
    n, a = p["gas.polytropic_exponent"], p["strut.area_pneumatic"]
    v10, p10 = p["gas.primary.volume"], p["gas.primary.pressure"]
    v20, p20 = p["gas.secondary.volume"], p["gas.secondary.pressure"]
    p1 = p10 * (v10 / (v10 - a * s)) ** n
    if v20 > 0 and p1 > p20:
        p1 = ((p10 ** (1 / n) * v10 + p20 ** (1 / n) * v20) / (v10 + v20 - a * s)) ** n
    return (p1 - p["ambient_pressure"]) * a


@pytest.mark.parametrize(
    "case",
    [
        {},  # static point in stage 2
        {"upper.mass": 800.0},  # static point in stage 1
        {"gas.secondary.volume": 0.0},  # single stage
    ],
)
def test_closed_forms_solve_the_static_equilibrium_of_the_gas_law(case):
    p = {**GAS, **case}
    c = metrics.closed_forms(p)
    w = p["upper.mass"] * p["gravity"]
    s_s = c["static_stroke"]
    close("gas force at the static stroke = weight", gas_force(p, s_s), w, rel=1e-10)
    close(
        "static pressure",
        c["static_pressure"],
        p["ambient_pressure"] + w / p["strut.area_pneumatic"],
        rel=1e-12,
    )
    close(
        "static volume",
        c["static_volume"],
        p["gas.primary.volume"]
        + p["gas.secondary.volume"] * (s_s > c["breakover_stroke"])
        - p["strut.area_pneumatic"] * s_s,
        rel=1e-9,
    )
    h = 1e-7
    k_num = (gas_force(p, s_s + h) - gas_force(p, s_s - h)) / (2 * h)
    close("static stiffness = dF/ds", c["static_stiffness"], k_num, rel=1e-6)
    if p["gas.secondary.volume"] > 0:
        close(
            "p(s_b) = p20",
            gas_force(p, c["breakover_stroke"] * (1 - 1e-12)),
            (p["gas.secondary.pressure"] - p["ambient_pressure"]) * p["strut.area_pneumatic"],
            rel=1e-9,
        )
    else:
        assert c["breakover_stroke"] == math.inf, c
    kt = p["tire.stiffness"]
    close(
        "series stiffness: 1/k = 1/k_s + 1/k_t",
        1 / c["series_stiffness"],
        1 / c["static_stiffness"] + 1 / kt,
        rel=1e-12,
    )
    # The 2-DOF linear eigenfrequency: M x'' + K x = 0 with K = [[k_s, -k_s], [-k_s, k_s + k_t]].
    k_s = c["static_stiffness"]
    mm = np.diag([p["upper.mass"], p["lower.mass"]])
    kk = np.array([[k_s, -k_s], [-k_s, k_s + kt]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(mm, kk)).real)[0]
    close(
        "2-DOF heave frequency", c["heave_frequency_2dof"], math.sqrt(w2) / (2 * math.pi), rel=1e-9
    )
    # The series (1-DOF) frequency is the 2-DOF one with a massless wheel.
    light = metrics.closed_forms({**p, "lower.mass": 1e-6})
    close(
        "heave frequency = 2-DOF with a massless wheel",
        c["heave_frequency"],
        light["heave_frequency_2dof"],
        rel=1e-6,
    )


def test_upward_crossings_are_interpolated_between_coarse_samples():
    """A sine sampled 36.5 times a period: the crossings fall anywhere between samples, and the
    linear interpolation puts them within O((w dt)^3) of the true ones, so the periods agree to
    about 1e-4 (each crossing taken at a sample would scatter them by dt / T = 3 %)."""
    f = 2.0
    t = np.arange(0.0, 10.0, 1.0 / (36.5 * f))
    r = metrics.oscillation_frequency(t, np.sin(2 * math.pi * f * t + 0.3))
    close("frequency from coarse samples", r["frequency"], f, rel=1e-5)
    below_spread = r["period_spread"]
    assert below_spread < 5e-4, f"period spread {below_spread:.3e} (bound 5e-4)"
    # A decaying sine with exactly three positive maxima after t_start has a damping ratio.
    t = np.linspace(0.0, 1.55, 15501)
    y = np.exp(-0.1 * 4 * math.pi * t) * np.sin(4 * math.pi * t + 0.2)
    r3 = metrics.oscillation_frequency(t, y)
    assert np.isfinite(r3["damping_ratio"]), r3


def test_window_edges_have_a_relative_tolerance():
    """[a, b] widened by 1e-9 max(1, b) on both sides (sample times carry round-off)."""
    w = metrics._window
    a, b = 5.0, 6.25
    eps = 1e-9 * 6.25
    t = np.array([a - eps, a - 4e-9, a - 7e-9, a, b, b + 4e-9, b + 7e-9, b + eps])
    got = list(w(t, a, b))
    want = [True, True, False, True, True, True, False, True]
    assert got == want, f"window [{a}, {b}]: {got} != {want}"
    # Below b = 1 the tolerance is 1e-9 (absolute).
    t = np.array([0.5 - 1.5e-9, 0.5 - 0.5e-9, 0.75 + 0.5e-9, 0.75 + 1.5e-9])
    got = list(w(t, 0.5, 0.75))
    assert got == [False, True, True, False], f"window [0.5, 0.75]: {got}"


def test_transmissibility_with_a_three_period_window():
    amps = [0.004] * 10 + [0.006] * 6
    r = metrics.transmissibility(sine_response(amps), 0.01, 2.0, 10, window_periods=3)
    # Evaluation window [5, 6.5] s, settling check [3.5, 5] s.
    close("T", r["T"], 0.6, rel=1e-6)
    close("T_previous", r["T_previous"], 0.4, rel=1e-6)
    close(
        "secondary fraction of [5, 6.5] s (on after 6.25 s)",
        r["secondary_fraction"],
        1 / 6,
        abs_=2e-3,
    )


def test_bump_lift_off_at_t0_and_from_the_first_sample():
    m = metrics.bump_metrics(bump(off_from=0.6, off_to=0.7), PARAMS, t0=0.6)
    close("lift_off_time at t0 itself", m["lift_off_time"], 0.6, abs_=1e-12)
    close("airborne_duration from t0", m["airborne_duration"], 0.1, abs_=1e-12)
    data = bump()
    data["tire.in_contact"][0] = False
    m0 = metrics.bump_metrics(data, PARAMS, t0=0.0)
    # The first sample has no interval before it; 30 + 100 samples of 1 ms off.
    close("airborne_duration with t0 = 0", m0["airborne_duration"], 0.13, abs_=1e-12)
    close("lift_off_time at the first sample", m0["lift_off_time"], 0.0, abs_=0.0)


def test_write_csv_uses_ten_significant_digits(tmp_path):
    data = table({"time": [0.0, 1.0], "x": [1.0 / 3.0, 2.5e-20]})
    path = tmp_path / "r.csv"
    metrics.write_csv(path, data)
    lines = path.read_text().splitlines()
    assert lines == ["time,x", "0,0.3333333333", "1,2.5e-20"], lines
