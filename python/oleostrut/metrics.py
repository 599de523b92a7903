"""The figures of docs/oleostrut.md §8 computed from FMU output, and the closed forms of §4 and §8.1
that the report puts beside them. Plain numpy on structured arrays: a *result* is what
``fmpy.simulate_fmu`` or ``fmu.simulate`` returns (a ``time`` column plus one column per
recorded variable, named as in docs/oleostrut.md §12).
"""

from __future__ import annotations

import math

import numpy as np


def trapezoid(y, x) -> float:
    """Trapezoidal integral of samples y(x)."""
    y, x = np.asarray(y, float), np.asarray(x, float)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def first_compression(result) -> int:
    """Index of the peak stroke: the first compression is result[: index + 1]."""
    return int(np.argmax(result["strut.stroke"]))


def energy_error_max(result) -> float:
    """Largest |energy.balance_error| (J) of a run (docs/oleostrut.md §7)."""
    return float(np.max(np.abs(result["energy.balance_error"])))


# -- §8.2 landing --------------------------------------------------------------------------------


def landing_metrics(data, params: dict) -> dict:
    """Figures of a landing over the first compression t <= t_pk = argmax stroke (docs/oleostrut.md
    §8.2)."""
    m_u, g = params["upper.mass"], params["gravity"]
    lam, v0 = params["lift_fraction"], params["initial.sink_speed"]
    s_max = params["strut.stroke_max"]
    k = first_compression(data)
    first = data[: k + 1]
    s_pk = float(first["strut.stroke"].max())
    f_pk = float(first["strut.force"].max())
    a_pk = float(first["upper.acceleration"].max())
    e_kin = 0.5 * m_u * v0**2
    dy_u = -float(first["upper.position"].min())
    e_in_pot = e_kin + (1.0 - lam) * m_u * g * dy_u
    # Work on the strut over the first compression, trapezoidal on the 1 ms output grid.
    absorbed = trapezoid(first["strut.force"] * first["strut.stroke_rate"], first["time"])
    return {
        "lift_fraction": lam,
        "t_pk": float(first["time"][-1]),
        "stroke_peak": s_pk,
        "stroke_peak_rel": s_pk / s_max,
        "force_peak": f_pk,
        "load_factor_peak": f_pk / (m_u * g),
        "accel_peak": a_pk,
        "ratio": a_pk * s_pk / v0**2,  # paper eq. 8 with E_in = M_U v0^2 / 2
        "ratio_with_potential": m_u * a_pk * s_pk / (2.0 * e_in_pot),
        "ratio_force": f_pk * s_pk / (2.0 * e_kin),
        "efficiency": absorbed / (f_pk * s_pk),
        "absorbed_energy": absorbed,
        "kinetic_energy": e_kin,
        "tire_force_peak": float(first["tire.force"].max()),
        "secondary_opened": bool(np.any(first["gas.secondary_active"])),
        "energy_error_max": energy_error_max(data),
    }


def format_landing(m: dict) -> str:
    """The landing figures as the lines that ``oleostrut landing`` prints."""
    return "\n".join(
        [
            f"first compression ends at t_pk  {m['t_pk']:10.4f} s",
            f"peak strut force F_pk           {m['force_peak'] / 1e3:10.2f} kN",
            f"peak stroke s_pk                {m['stroke_peak'] * 1e3:10.2f} mm",
            f"peak load factor N_pk           {m['load_factor_peak']:10.3f}",
            f"peak deceleration a_pk          {m['accel_peak']:10.2f} m/s2",
            f"ratio a_pk s_pk / v0^2          {m['ratio']:10.4f}   (paper eq. 8, E_in = M_U "
            "v0^2/2)",
            f"  with potential energy in E_in {m['ratio_with_potential']:10.4f}",
            f"  with F_pk for M_U a_pk        {m['ratio_force']:10.4f}",
            f"absorber efficiency             {m['efficiency']:10.4f}",
            f"energy balance error (max |.|)  {m['energy_error_max']:10.3e} J"
            f" = {m['energy_error_max'] / m['kinetic_energy']:.2e} of M_U v0^2/2",
        ]
    )


def write_csv(path, result) -> None:
    """Write a result as CSV: one column per recorded variable, SI units, header = names."""
    names = result.dtype.names
    data = np.column_stack([result[n].astype(float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


# -- §8.3 bump -----------------------------------------------------------------------------------


def bump_metrics(data, params: dict, t0: float) -> dict:
    """Peak (and minimum) load-factor increment, stroke range, tyre lift-off (docs/oleostrut.md
    §8.3)."""
    w = params["upper.mass"] * params["gravity"]
    dn = (data["strut.force"] - w) / w
    s = data["strut.stroke"]
    t = data["time"]
    off = ~data["tire.in_contact"]
    dt = np.diff(t, prepend=t[0])
    after = t >= t0
    lift = bool(np.any(off & after))
    return {
        "delta_n_max": float(dn.max()),
        "delta_n_min": float(dn.min()),
        "t_delta_n_max": float(t[int(np.argmax(dn))]),
        "stroke_static": float(s[0]),
        "stroke_min": float(s.min()),
        "stroke_max": float(s.max()),
        "stroke_range": float(s.max() - s.min()),
        "force_peak": float(data["strut.force"].max()),
        "tire_force_peak": float(data["tire.force"].max()),
        "tire_force_min": float(data["tire.force"].min()),
        "lift_off": lift,
        "lift_off_time": float(t[np.argmax(off & after)]) if lift else None,
        "airborne_duration": float(np.sum(dt[off & after])),  # sampled at the output grid
        "secondary_opened": bool(np.any(data["gas.secondary_active"])),
        "energy_error_max": energy_error_max(data),
    }


# -- §8.4 transmissibility -------------------------------------------------------------------------


def sine_windows(frequency: float, settling_periods: int, window_periods: int = 5):
    """(evaluation window, settling-check window) of docs/oleostrut.md §8.4, as (t_start, t_end)
    pairs."""
    f, n = frequency, settling_periods
    return (n / f, (n + window_periods) / f), ((n - window_periods) / f, n / f)


def _window(t, a, b):
    eps = 1e-9 * max(1.0, b)
    return (t >= a - eps) & (t <= b + eps)


def transmissibility(
    data, amplitude: float, frequency: float, settling_periods: int, window_periods: int = 5
) -> dict:
    """T = (max y_U - min y_U)/(2Z) over [N_s/f, (N_s+5)/f]; the same over the 5 periods before
    as the settling check; plus the jacking (mean stroke), wheel hop and stage of the window."""
    (a, b), (c, d) = sine_windows(frequency, settling_periods, window_periods)
    t, y = data["time"], data["upper.position"]
    m, mp = _window(t, a, b), _window(t, c, d)
    tr = float((y[m].max() - y[m].min()) / (2.0 * amplitude))
    tr_prev = float((y[mp].max() - y[mp].min()) / (2.0 * amplitude))
    s = data["strut.stroke"][m]
    # Peak-to-peak of y_U per forcing period over the evaluation window: equal for a response at
    # the forcing period, alternating for a period-2 (subharmonic) one.
    ptp = []
    for k in range(window_periods):
        mk = _window(t, a + k / frequency, a + (k + 1) / frequency)
        ptp.append(float(np.ptp(y[mk])))
    ptp = np.array(ptp)
    s_ptp = float((ptp.max() - ptp.min()) / ptp.max()) if ptp.max() > 0 else 0.0
    return {
        "amplitude": amplitude,
        "frequency": frequency,
        "settling_periods": settling_periods,
        "T": tr,
        "T_previous": tr_prev,
        "settling_change": tr / tr_prev - 1.0 if tr_prev > 0 else float("nan"),
        "stroke_mean": float(s.mean()),
        "stroke_min": float(s.min()),
        "stroke_max": float(s.max()),
        "force_peak": float(data["strut.force"][m].max()),
        "wheel_hop": bool(np.any(~data["tire.in_contact"][m])),
        "period_ptp_spread": s_ptp,
        "secondary_fraction": float(np.mean(data["gas.secondary_active"][m])),
    }


def transmissibility_peak(rows) -> dict:
    """The largest T of a frequency grid (rows: transmissibility dicts of one config and Z)."""
    best = max(rows, key=lambda r: r["T"])
    return {"T_peak": best["T"], "f_peak": best["frequency"]}


# -- checks against closed forms (static stroke, stiffness, break-over, heave frequency) ----------


def oscillation_frequency(t, y, t_start: float = 0.0) -> dict:
    """Frequency of a lightly damped free oscillation from its upward crossings of the mean
    (linear interpolation between samples), over t >= t_start."""
    m = t >= t_start
    t, y = t[m], y[m] - np.mean(y[m])
    i = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    if tc.size < 3:
        raise ValueError("fewer than two periods in the oscillation")
    periods = np.diff(tc)
    # Damping ratio from the decay of successive maxima (logarithmic decrement).
    j = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0))[0] + 1
    zeta = float("nan")
    if j.size >= 3:
        delta = np.polyfit(np.arange(j.size), np.log(y[j]), 1)[0]
        zeta = float(-delta / math.sqrt(4 * math.pi**2 + delta**2))
    return {
        "frequency": float(1.0 / periods.mean()),
        "periods": int(periods.size),
        "period_spread": float(periods.std() / periods.mean()),
        "damping_ratio": zeta,
    }


def secant_stiffness(stroke, gas_force) -> float:
    """Least-squares slope dF_g/ds of (stroke, gas force) samples: the tangent stiffness at the
    middle of a small symmetric oscillation (to second order in its amplitude)."""
    return float(np.polyfit(stroke, gas_force, 1)[0])


def breakover_from_landing(data, p20: float) -> float:
    """Stroke at which the gas pressure reaches the secondary pre-charge p20, from the samples of
    a compression: quadratic fit p(s) of the last three stage-1 samples, solved for p = p20 (the
    pressure law has a slope kink at s_b, so the fit uses one side of it only)."""
    active = data["gas.secondary_active"]
    if not np.any(active):
        raise ValueError("the secondary stage never opened")
    j = int(np.argmax(active))  # first stage-2 sample
    if j < 3:
        raise ValueError("too few stage-1 samples before break-over")
    s = data["strut.stroke"][j - 3 : j]
    p = data["gas.pressure"][j - 3 : j]
    c = np.polyfit(s, p, 2)
    roots = np.roots(c - np.array([0.0, 0.0, p20]))
    roots = roots[np.isreal(roots)].real
    return float(roots[np.argmin(np.abs(roots - s[-1]))])


def closed_forms(params: dict) -> dict:
    """docs/oleostrut.md §4 and §8.1 in closed form: break-over stroke, static stroke, static
    stiffness and
    the heave frequency of the static stiffness in series with the tyre (and the 2-DOF linear
    eigenfrequency, which includes the wheel mass)."""
    n, pa, aa = (
        params["gas.polytropic_exponent"],
        params["ambient_pressure"],
        params["strut.area_pneumatic"],
    )
    v10, p10 = params["gas.primary.volume"], params["gas.primary.pressure"]
    v20, p20 = params["gas.secondary.volume"], params["gas.secondary.pressure"]
    m_u, m_l, g, kt = (
        params["upper.mass"],
        params["lower.mass"],
        params["gravity"],
        params["tire.stiffness"],
    )
    s_b = v10 / aa * (1.0 - (p10 / p20) ** (1.0 / n)) if v20 > 0 else math.inf
    p_s = pa + m_u * g / aa
    if v20 > 0 and p_s > p20:
        v_s = (v10 * p10 ** (1 / n) + v20 * p20 ** (1 / n)) / p_s ** (1 / n)
        s_s = (v10 + v20 - v_s) / aa
    else:
        v_s = v10 * (p10 / p_s) ** (1 / n)
        s_s = (v10 - v_s) / aa
    k_s = n * p_s * aa**2 / v_s
    k_ser = k_s * kt / (k_s + kt)
    # 2-DOF undamped linearisation about the static point: the lower root of
    # w^4 - w^2 (K_s/M_U + (K_s + k_t)/M_L) + K_s k_t/(M_U M_L) = 0.
    b = k_s / m_u + (k_s + kt) / m_l
    c = k_s * kt / (m_u * m_l)
    w2 = 0.5 * (b - math.sqrt(b * b - 4 * c))
    return {
        "breakover_stroke": s_b,
        "static_pressure": p_s,
        "static_volume": v_s,
        "static_stroke": s_s,
        "static_stiffness": k_s,
        "series_stiffness": k_ser,
        "heave_frequency": math.sqrt(k_ser / m_u) / (2 * math.pi),
        "heave_frequency_2dof": math.sqrt(w2) / (2 * math.pi),
    }
