"""Scenario inputs and metrics of MODEL.md §8 computed from an FMPy result of OleoStrut.fmu.

Plain numpy, no FMPy import: ``examples/landing.py`` and ``tests/python`` share it.
A *result* is the structured array that ``fmpy.simulate_fmu`` returns (a ``time`` column plus
one column per recorded variable, named as in MODEL.md §12).
"""

from __future__ import annotations

from dataclasses import dataclass, asdict

import numpy as np

# MODEL.md §8.3, semi-prepared bump.
BUMP_SEMI_PREPARED = dict(height=0.0532, length=0.6096, speed=3.0, t0=0.2)


def parameters(model_description, start_values=None) -> dict[str, float]:
    """Parameter values of a run: the start values of the model description, overridden by
    ``start_values`` (as passed to ``simulate_fmu``). Numeric parameters only."""
    values = {}
    for v in model_description.modelVariables:
        if v.causality == "parameter" and v.start is not None and v.type != "Boolean":
            try:
                values[v.name] = float(v.start)
            except ValueError:
                pass
    values.update({k: float(x) for k, x in (start_values or {}).items()})
    return values


@dataclass
class LandingMetrics:
    """The figures of a landing (MODEL.md §8.2), over the first compression t <= t_pk."""

    t_pk: float  # s, time of the peak stroke
    stroke_peak: float  # m, s_pk
    force_peak: float  # N, F_pk
    load_factor_peak: float  # 1, N_pk = F_pk / (M_U g)
    accel_peak: float  # m/s2, a_pk = max upper.acceleration
    ratio: float  # a_pk s_pk / v_0^2 (paper eq. 8 with E_in = M_U v_0^2 / 2)
    ratio_with_potential: float  # E_in + (1 - lambda) M_U g dy_U
    ratio_force: float  # F_pk in place of M_U a_pk
    efficiency: float  # integral of F_s sdot dt / (F_pk s_pk)
    kinetic_energy: float  # J, E_in = M_U v_0^2 / 2
    energy_error_max: float  # J, max |energy.balance_error| over the whole run

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def first_compression(result) -> int:
    """Index of the peak stroke: the first compression is result[: index + 1]."""
    return int(np.argmax(result["strut.stroke"]))


def landing_metrics(result, params: dict[str, float]) -> LandingMetrics:
    """Landing figures from a result that records strut.stroke, strut.stroke_rate, strut.force,
    upper.acceleration, upper.position and energy.balance_error on a fine, uniform output grid."""
    m_u = params["upper.mass"]
    g = params["gravity"]
    lam = params["lift_fraction"]
    v0 = params["initial.sink_speed"]

    k = first_compression(result)
    first = result[: k + 1]
    s_pk = float(first["strut.stroke"].max())
    f_pk = float(first["strut.force"].max())
    a_pk = float(first["upper.acceleration"].max())
    e_kin = 0.5 * m_u * v0**2
    dy_u = -float(first["upper.position"].min())
    e_in_pot = e_kin + (1.0 - lam) * m_u * g * dy_u
    # Trapezoidal rule on the output grid: good to the grid's resolution (1 ms here).
    power = first["strut.force"] * first["strut.stroke_rate"]
    absorbed = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(first["time"])))

    return LandingMetrics(
        t_pk=float(first["time"][-1]),
        stroke_peak=s_pk,
        force_peak=f_pk,
        load_factor_peak=f_pk / (m_u * g),
        accel_peak=a_pk,
        ratio=a_pk * s_pk / v0**2,
        ratio_with_potential=m_u * a_pk * s_pk / (2.0 * e_in_pot),
        ratio_force=f_pk * s_pk / (2.0 * e_kin),
        efficiency=absorbed / (f_pk * s_pk),
        kinetic_energy=e_kin,
        energy_error_max=energy_error_max(result),
    )


def energy_error_max(result) -> float:
    """Largest |energy.balance_error| (J) of a run (MODEL.md §7)."""
    return float(np.max(np.abs(result["energy.balance_error"])))


def format_landing(m: LandingMetrics) -> str:
    """The landing figures as the lines that examples/landing.py prints."""
    return "\n".join(
        [
            f"first compression ends at t_pk  {m.t_pk:10.4f} s",
            f"peak strut force F_pk           {m.force_peak / 1e3:10.2f} kN",
            f"peak stroke s_pk                {m.stroke_peak * 1e3:10.2f} mm",
            f"peak load factor N_pk           {m.load_factor_peak:10.3f}",
            f"peak deceleration a_pk          {m.accel_peak:10.2f} m/s2",
            f"ratio a_pk s_pk / v0^2          {m.ratio:10.4f}   (paper eq. 8, E_in = M_U v0^2/2)",
            f"  with potential energy in E_in {m.ratio_with_potential:10.4f}",
            f"  with F_pk for M_U a_pk        {m.ratio_force:10.4f}",
            f"absorber efficiency             {m.efficiency:10.4f}",
            f"energy balance error (max |.|)  {m.energy_error_max:10.3e} J"
            f" = {m.energy_error_max / m.kinetic_energy:.2e} of M_U v0^2/2",
        ]
    )


def bump_profile(t, height, length, speed, t0):
    """Road height and rate of the 1 - cos bump of MODEL.md §8.3 at times t."""
    t = np.asarray(t, dtype=float)
    on = (t >= t0) & (t <= t0 + length / speed)
    phase = 2.0 * np.pi * speed * (t - t0) / length
    z = np.where(on, 0.5 * height * (1.0 - np.cos(phase)), 0.0)
    zdot = np.where(on, 0.5 * height * (2.0 * np.pi * speed / length) * np.sin(phase), 0.0)
    return z, zdot


def bump_input(height, length, speed, t0, t_end, dt=1e-3):
    """FMPy input table (columns time, road.height, road.rate) of the bump on a dt grid, with the
    bump's start and end as extra samples so that the linear interpolation does not cut them."""
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    t = np.unique(np.concatenate([t, [t0, t0 + length / speed]]))
    t = t[np.concatenate([[True], np.diff(t) > 1e-12])]  # no near-duplicates (FMPy: events)
    z, zdot = bump_profile(t, height, length, speed, t0)
    table = np.zeros(t.size, dtype=[("time", float), ("road.height", float), ("road.rate", float)])
    table["time"], table["road.height"], table["road.rate"] = t, z, zdot
    return table


def write_csv(path, result) -> None:
    """Write a result as CSV: one column per recorded variable, SI units, header = names."""
    names = result.dtype.names
    data = np.column_stack([result[n].astype(float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
