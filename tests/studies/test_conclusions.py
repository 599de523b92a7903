"""The paper's four conclusions on the reduced-grid run (the landing and bump grids of --quick are
the full ones; the sine grid is reduced to six frequencies around both resonances).

Each conclusion is asserted as the paper states it (which strut is lower or higher), not with
margins taken from this code's earlier numbers; the figures it compares are recomputed here from
the report's raw time series (timeseries/*.csv), independently of the metrics module, and the
landing's absorbed energy is checked against the energy the two masses lost (Newton), which no
definition in the code makes true.

Numbers of this design, for orientation only (full grid, tolerance 1e-6):
  landing  lambda=2/3: N_pk 2.544 single / 2.737 double (+7.6 %), eta 0.713 / 0.819 (+0.106),
                       s_pk 276.7 / 208.0 mm (-24.8 %)
           lambda=1:   N_pk 1.877 / 2.344 (+24.9 %), eta 0.876 / 0.892 (+0.016), s_pk -27.0 %
  paved bump:  dN_max 0.009484 for both (relative difference ~1e-9)
  semi-prepared: dN_max 0.523 / 0.386 (-26 %); unprepared: 1.388 / 0.889 (-36 %)
  peak T at 50 mm: 3.115 (1.6 Hz) / 1.987 (1.1 Hz) (-36 %); at 20 mm: 2.973 / 2.637 (-11 %)
"""

from __future__ import annotations

import os

import numpy as np
import pytest

# Trapezoidal quadrature on the 1 ms output grid: the energy integrals below and the report's
# agree to 7e-5 (measured, O(h^2)); 3e-4 is that with a factor of 4.
QUADRATURE = 3e-4


def by(rows, **keys):
    found = [r for r in rows if all(r[k] == v for k, v in keys.items())]
    assert len(found) == 1, keys
    return found[0]


def conclusion(results, cid):
    return next(c for c in results["conclusions"] if c["id"] == cid)


def series(quick_report, name):
    path = os.path.join(quick_report["out"], "timeseries", name)
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def trapezoid(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


LAMBDAS = [2 / 3, 1.0]


@pytest.mark.parametrize("lam", LAMBDAS, ids=["lambda=2/3", "lambda=1"])
def test_landing_double_stage_more_efficient_but_not_lower_peak(results, lam):
    """Paper: the double stage is better for landing (lower peak load factor, higher efficiency).
    Here only the efficiency (and stroke) part holds: the double stage's peak load factor is
    HIGHER."""
    rows = results["landing"]
    s = by(rows, config="single", lift_fraction=pytest.approx(lam))
    d = by(rows, config="double", lift_fraction=pytest.approx(lam))
    assert d["efficiency"] > s["efficiency"]
    assert d["load_factor_peak"] > s["load_factor_peak"]
    assert d["stroke_peak"] < s["stroke_peak"]
    assert conclusion(results, "landing")["verdict"] == "partly holds"


@pytest.mark.parametrize("cfg", ["single", "double"])
@pytest.mark.parametrize("lam", LAMBDAS, ids=["lambda=2/3", "lambda=1"])
def test_landing_figures_from_the_raw_series(quick_report, results, params, cfg, lam):
    """N_pk, s_pk and the efficiency eta = integral(F ds) / (F_pk s_pk) recomputed from the
    1 ms series: the integral over the stroke samples, not over time with the stroke rate as the
    metrics module does, so the FMU's stroke and stroke rate must agree as well."""
    r = by(results["landing"], config=cfg, lift_fraction=pytest.approx(lam))
    d = series(quick_report, f"landing_{cfg}_lambda{lam:.3f}.csv")
    k = int(np.argmax(d["strut.stroke"]))
    first = d[: k + 1]
    f_pk, s_pk = first["strut.force"].max(), first["strut.stroke"].max()
    weight = params["upper.mass"] * params["gravity"]
    assert r["load_factor_peak"] == pytest.approx(f_pk / weight, rel=1e-9)
    assert r["stroke_peak"] == pytest.approx(s_pk, rel=1e-9)
    eta = trapezoid(first["strut.force"], first["strut.stroke"]) / (f_pk * s_pk)
    assert r["efficiency"] == pytest.approx(eta, rel=QUADRATURE)


@pytest.mark.parametrize("cfg", ["single", "double"])
@pytest.mark.parametrize("lam", LAMBDAS, ids=["lambda=2/3", "lambda=1"])
def test_landing_absorbed_energy_is_the_energy_the_masses_lost(
    quick_report, results, params, cfg, lam
):
    """Work-energy over the first compression, from the two masses' equations of motion
    (docs/oleostrut.md §6.1): M_U dv_U = (F_s - (1 - lambda) M_U g) dt and
    M_L dv_L = (F_t - F_s - M_L g) dt give
    integral(F_s sdot dt) = (kinetic + potential energy lost) + integral(F_t v_L dt),
    the last term being minus the work done on the tyre. The left side is the report's absorbed
    energy; the right side uses only positions, velocities and the tyre force."""
    r = by(results["landing"], config=cfg, lift_fraction=pytest.approx(lam))
    d = series(quick_report, f"landing_{cfg}_lambda{lam:.3f}.csv")
    first = d[: int(np.argmax(d["strut.stroke"])) + 1]
    m_u, m_l, g = params["upper.mass"], params["lower.mass"], params["gravity"]
    v_u, v_l = first["upper.velocity"], first["lower.velocity"]
    y_u, y_l = first["upper.position"], first["lower.position"]
    kinetic = 0.5 * m_u * (v_u[0] ** 2 - v_u[-1] ** 2) + 0.5 * m_l * (v_l[0] ** 2 - v_l[-1] ** 2)
    potential = (1.0 - lam) * m_u * g * (y_u[0] - y_u[-1]) + m_l * g * (y_l[0] - y_l[-1])
    tyre = trapezoid(first["tire.force"] * v_l, first["time"])
    assert tyre < 0.0  # the tyre absorbed some of it
    assert r["absorbed_energy"] == pytest.approx(kinetic + potential + tyre, rel=QUADRATURE)


def test_paved_bump_identical(results):
    s = by(results["bump"], config="single", surface="paved")
    d = by(results["bump"], config="double", surface="paved")
    assert s["delta_n_max"] > 0.005  # a response, not a trivially zero one
    assert d["delta_n_max"] == pytest.approx(s["delta_n_max"], rel=1e-6)
    assert d["delta_n_min"] == pytest.approx(s["delta_n_min"], rel=1e-6)
    assert d["stroke_range"] == pytest.approx(s["stroke_range"], rel=1e-6)
    assert not d["secondary_opened"] and not s["lift_off"] and not d["lift_off"]
    assert conclusion(results, "paved")["verdict"] == "holds"


@pytest.mark.parametrize("surface", ["semi-prepared", "unprepared"])
def test_large_bumps_double_stage_lower(quick_report, results, params, surface):
    s = by(results["bump"], config="single", surface=surface)
    d = by(results["bump"], config="double", surface=surface)
    assert d["delta_n_max"] < s["delta_n_max"]
    assert d["secondary_opened"]  # it is the soft second stage that does it
    # Delta N_max = max (F_s - M_U g) / (M_U g) (docs/oleostrut.md §8.3), from the raw series.
    weight = params["upper.mass"] * params["gravity"]
    for r in (s, d):
        ts = series(quick_report, f"bump_{r['config']}_{surface}.csv")
        assert r["delta_n_max"] == pytest.approx(ts["strut.force"].max() / weight - 1, rel=1e-9)
        assert bool(np.any(ts["gas.secondary_active"])) == r["secondary_opened"]
    assert conclusion(results, "large_bumps")["verdict"] == "holds"


def test_bump_lift_off_on_the_unprepared_bump(quick_report, results):
    """The unprepared bump throws both wheels off the ground; on the semi-prepared bump the
    double stage keeps its tyre loaded and the single stage comes closer to lift-off (it is at
    its edge: its tyre force falls to within 0.1 kN of zero, or to zero for a few ms, depending
    on the last digits of the integration). The flags and minima are recomputed from the raw
    series: lift-off = tire.in_contact false after the bump's start t0 = 0.2 s."""
    for cfg in ("single", "double"):
        for surface in ("semi-prepared", "unprepared"):
            r = by(results["bump"], config=cfg, surface=surface)
            ts = series(quick_report, f"bump_{cfg}_{surface}.csv")
            off = (ts["tire.in_contact"] == 0) & (ts["time"] >= 0.2)
            assert r["lift_off"] == bool(np.any(off))
            assert r["tire_force_min"] == pytest.approx(ts["tire.force"].min(), abs=1e-6)
            assert np.all(ts["tire.force"][off] == 0.0)  # unilateral: no pull when airborne
        assert by(results["bump"], config=cfg, surface="unprepared")["lift_off"]
    single = by(results["bump"], config="single", surface="semi-prepared")
    double = by(results["bump"], config="double", surface="semi-prepared")
    assert not double["lift_off"] and double["tire_force_min"] > 0.0
    assert single["tire_force_min"] < double["tire_force_min"]


def test_transmissibility_double_stage_lower_at_large_amplitude(results):
    pk = {(p["config"], p["amplitude"]): p for p in results["sine_peaks"]}
    big = {c: pk[(c, 0.05)]["T_peak"] for c in ("single", "double")}
    small = {c: pk[(c, 0.02)]["T_peak"] for c in ("single", "double")}
    gain_big = 1.0 - big["double"] / big["single"]
    gain_small = 1.0 - small["double"] / small["single"]
    assert gain_big > 0.0
    # "at large amplitude": the advantage grows with the amplitude.
    assert gain_big > gain_small
    # The double stage's resonance moves down with amplitude (softening second stage), the
    # single stage's does not (its gas spring only hardens as it jacks down).
    assert pk[("double", 0.05)]["f_peak"] < pk[("double", 0.02)]["f_peak"]
    assert pk[("single", 0.05)]["f_peak"] >= pk[("single", 0.02)]["f_peak"]
    assert conclusion(results, "transmissibility")["verdict"] == "holds"


def test_sine_settled(results):
    """The settling check on the reduced grid: every case within 1 % over its last 10 periods."""
    assert results["sine_settling"]["not_settled"] == []
    assert results["sine_settling"]["max_abs_change"] < 0.01
