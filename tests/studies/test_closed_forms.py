"""Metrics computed from FMU output (the study functions on short runs) against closed forms
written out here, independently of the package (docs/oleostrut.md §4 and §8.1):

* static stroke: the gas law inverted for F_g = M_U g;
* static stiffness K_s = n p_s A_a^2 / V_s;
* break-over stroke s_b = (V_10/A_a) [1 - (p_10/p_20)^(1/n)];
* small-amplitude heave frequency sqrt(K_ser/M_U)/(2 pi), K_ser = K_s k_t/(K_s + k_t).

The heave frequency and the stiffness come from a free oscillation of 1.2 mm about the static
point with the seal friction switched off (scenarios.check_cases): 300 N of Coulomb friction
would hold the strut against the 343 N force step that starts it, and the mass would bounce on
the tyre alone. What is left (orifice and tyre damping, damping ratio about 0.007) shifts the
frequency by ~3e-5; the wheel mass, left out of the series formula, by -5e-4; the gas spring's
nonlinearity over 1 % of its column by less than 1e-4. The tolerance, 0.1 %, covers these.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from oleostrut import configurations, fmu, metrics
from oleostrut.studies import config, runner, scenarios

CONFIGS = ("single", "double")


def design(model, cfg):
    """The parameter values of a configuration (model-description defaults + §9 charges)."""
    return model.parameters(configurations.CONFIGS[cfg])


def static_point(p):
    """Closed-form static equilibrium under the full weight (lambda = 0): the gas force
    (p - p_atm) A_a = M_U g fixes p_s; the polytropic law(s) give the gas volume."""
    n, A = p["gas.polytropic_exponent"], p["strut.area_pneumatic"]
    p_s = p["ambient_pressure"] + p["upper.mass"] * p["gravity"] / A
    v10, p10, v20, p20 = (
        p["gas.primary.volume"],
        p["gas.primary.pressure"],
        p["gas.secondary.volume"],
        p["gas.secondary.pressure"],
    )
    if v20 == 0.0 or p_s <= p20:  # primary stage: p V1^n = p10 V10^n
        v_s = v10 * (p10 / p_s) ** (1.0 / n)
        s_s = (v10 - v_s) / A
    else:  # both charges at p_s: V1 + V2 = V10 + V20 - A s
        v_s = v10 * (p10 / p_s) ** (1.0 / n) + v20 * (p20 / p_s) ** (1.0 / n)
        s_s = (v10 + v20 - v_s) / A
    return p_s, v_s, s_s


def k_static(p):
    p_s, v_s, _ = static_point(p)
    return p["gas.polytropic_exponent"] * p_s * p["strut.area_pneumatic"] ** 2 / v_s


def outcome(model, cfg, kind):
    case = next(c for c in scenarios.check_cases([cfg]) if c.meta["kind"] == kind)
    out = runner.run_one(case, model)
    assert out.ok, out.error
    return out


@pytest.mark.parametrize("cfg", CONFIGS)
def test_static_stroke(model, cfg):
    p = design(model, cfg)
    _, _, s_s = static_point(p)
    assert s_s == pytest.approx(
        {"single": 0.220, "double": 0.070}[cfg], abs=1e-9
    )  # docs/oleostrut.md §9
    out = outcome(model, cfg, "static")
    s = out.data["strut.stroke"]
    assert s[0] == pytest.approx(s_s, rel=1e-7)
    assert np.ptp(s) < 1e-9  # it stays there: it is an equilibrium
    assert out.calculated["strut.static_stroke"] == pytest.approx(s_s, rel=1e-9)
    # Wheel and upper mass positions (§8.1): y_L = -delta_s, y_U = y_L - s_s.
    delta_s = (p["upper.mass"] + p["lower.mass"]) * p["gravity"] / p["tire.stiffness"]
    assert out.data["lower.position"][0] == pytest.approx(-delta_s, abs=1e-9)
    assert out.data["upper.position"][0] == pytest.approx(-delta_s - s_s, abs=1e-9)


@pytest.mark.parametrize("cfg", CONFIGS)
def test_static_stiffness(model, cfg):
    p = design(model, cfg)
    k_s = k_static(p)
    assert k_s == pytest.approx(383e3, rel=2e-3)  # docs/oleostrut.md §9: 383 kN/m for both
    out = outcome(model, cfg, "oscillation")
    # Secant of the FMU's gas force over stroke across the +-0.9 mm oscillation.
    assert out.metrics["static_stiffness"] == pytest.approx(k_s, rel=1e-3)
    assert out.calculated["strut.static_stiffness"] == pytest.approx(k_s, rel=1e-9)


def test_breakover_stroke(model):
    p = design(model, "double")
    n, A = p["gas.polytropic_exponent"], p["strut.area_pneumatic"]
    s_b = (
        p["gas.primary.volume"]
        / A
        * (1.0 - (p["gas.primary.pressure"] / p["gas.secondary.pressure"]) ** (1.0 / n))
    )
    assert s_b == pytest.approx(0.0851, abs=1e-4)  # docs/oleostrut.md §9
    case = scenarios.landing_cases(["double"], {}, config.FULL.landing)[0]
    r = fmu.simulate(model, case)
    d = r.data
    # From the samples of the landing: where the gas pressure reaches p_20.
    assert metrics.breakover_from_landing(d, p["gas.secondary.pressure"]) == pytest.approx(
        s_b, rel=1e-4
    )
    assert r.calculated["strut.breakover_stroke"] == pytest.approx(s_b, rel=1e-9)
    # The stage flag agrees with the stroke (1 mm away from s_b on either side).
    s, on = d["strut.stroke"], d["gas.secondary_active"]
    assert not np.any(on[s < s_b - 1e-3]) and np.all(on[s > s_b + 1e-3])


def test_single_stage_never_breaks_over(model):
    case = scenarios.landing_cases(["single"], {}, config.FULL.landing)[0]
    r = fmu.simulate(model, case)
    assert not np.any(r.data["gas.secondary_active"])
    assert r.calculated["strut.breakover_stroke"] > 1.0  # "infinite" (1e10 m)


@pytest.mark.parametrize("cfg", CONFIGS)
def test_heave_frequency(model, cfg):
    p = design(model, cfg)
    k_s, k_t = k_static(p), p["tire.stiffness"]
    k_ser = k_s * k_t / (k_s + k_t)
    f_closed = math.sqrt(k_ser / p["upper.mass"]) / (2.0 * math.pi)
    assert f_closed == pytest.approx(1.45, abs=0.01)
    out = outcome(model, cfg, "oscillation")
    m = out.metrics
    assert m["periods"] >= 6
    assert m["amplitude"] == pytest.approx(
        scenarios.OSCILLATION_LIFT * p["upper.mass"] * p["gravity"] / k_ser, rel=0.02
    )
    assert m["damping_ratio"] < 0.02  # lightly damped: the frequency is the undamped one
    assert m["heave_frequency"] == pytest.approx(f_closed, rel=1e-3)


def test_heave_identical_for_both_struts(model):
    """Same static pressure and volume: the same small-motion dynamics (docs/oleostrut.md §9)."""
    f = [outcome(model, c, "oscillation").metrics["heave_frequency"] for c in CONFIGS]
    assert f[0] == pytest.approx(f[1], rel=1e-6)


def test_package_closed_forms_agree(model):
    """The closed forms the report prints (metrics.closed_forms) are the ones above."""
    for cfg in CONFIGS:
        p = design(model, cfg)
        cf = metrics.closed_forms(p)
        assert cf["static_stroke"] == pytest.approx(static_point(p)[2], rel=1e-12)
        assert cf["static_stiffness"] == pytest.approx(k_static(p), rel=1e-12)
