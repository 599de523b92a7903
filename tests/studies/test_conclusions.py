"""The paper's four conclusions, asserted on the reduced-grid run with the margins its numbers
give (each margin is about half the difference found, so a design or model change that moves a
figure substantially fails here). The landing and bump grids of --quick are the full ones; the
sine grid is reduced to six frequencies around both resonances.

Numbers of this design (full grid, tolerance 1e-6):
  landing  lambda=2/3: N_pk 2.544 single / 2.737 double (+7.6 %), eta 0.713 / 0.819 (+0.106),
                       s_pk 276.7 / 208.0 mm (-24.8 %)
           lambda=1:   N_pk 1.877 / 2.344 (+24.9 %), eta 0.876 / 0.892 (+0.016), s_pk -27.0 %
  paved bump:  dN_max 0.009484 for both (relative difference ~1e-9)
  semi-prepared: dN_max 0.523 / 0.386 (-26 %); unprepared: 1.388 / 0.889 (-36 %)
  peak T at 50 mm: 3.115 (1.6 Hz) / 1.987 (1.1 Hz) (-36 %); at 20 mm: 2.973 / 2.637 (-11 %)
"""

from __future__ import annotations

import pytest


def by(rows, **keys):
    found = [r for r in rows if all(r[k] == v for k, v in keys.items())]
    assert len(found) == 1, keys
    return found[0]


def conclusion(results, cid):
    return next(c for c in results["conclusions"] if c["id"] == cid)


@pytest.mark.parametrize(
    "lam, eta_gain, n_excess, stroke_saving",
    [
        (2 / 3, 0.05, 0.04, 0.15),
        (1.0, 0.008, 0.12, 0.15),
    ],
)
def test_landing_double_stage_more_efficient_but_not_lower_peak(
    results, lam, eta_gain, n_excess, stroke_saving
):
    """Paper: the double stage is better for landing (lower peak load factor, higher efficiency).
    Here only the efficiency (and stroke) part holds: the double stage's peak load factor is
    HIGHER."""
    rows = results["landing"]
    s = by(rows, config="single", lift_fraction=pytest.approx(lam))
    d = by(rows, config="double", lift_fraction=pytest.approx(lam))
    assert d["efficiency"] - s["efficiency"] > eta_gain
    assert d["load_factor_peak"] / s["load_factor_peak"] - 1.0 > n_excess
    assert 1.0 - d["stroke_peak"] / s["stroke_peak"] > stroke_saving
    # The identity behind it: F_pk = W / (eta s_pk).
    for r in (s, d):
        assert r["force_peak"] == pytest.approx(
            r["absorbed_energy"] / (r["efficiency"] * r["stroke_peak"]), rel=1e-9
        )
    assert conclusion(results, "landing")["verdict"] == "partly holds"


def test_paved_bump_identical(results):
    s = by(results["bump"], config="single", surface="paved")
    d = by(results["bump"], config="double", surface="paved")
    assert s["delta_n_max"] > 0.005  # a response, not a trivially zero one
    assert d["delta_n_max"] == pytest.approx(s["delta_n_max"], rel=1e-6)
    assert d["delta_n_min"] == pytest.approx(s["delta_n_min"], rel=1e-6)
    assert d["stroke_range"] == pytest.approx(s["stroke_range"], rel=1e-6)
    assert not d["secondary_opened"] and not s["lift_off"] and not d["lift_off"]
    assert conclusion(results, "paved")["verdict"] == "holds"


@pytest.mark.parametrize("surface, reduction", [("semi-prepared", 0.13), ("unprepared", 0.18)])
def test_large_bumps_double_stage_lower(results, surface, reduction):
    s = by(results["bump"], config="single", surface=surface)
    d = by(results["bump"], config="double", surface=surface)
    assert 1.0 - d["delta_n_max"] / s["delta_n_max"] > reduction
    assert d["secondary_opened"]  # it is the soft second stage that does it
    assert conclusion(results, "large_bumps")["verdict"] == "holds"


def test_bump_lift_off_on_the_unprepared_bump(results):
    for cfg in ("single", "double"):
        assert by(results["bump"], config=cfg, surface="unprepared")["lift_off"]
    # On the semi-prepared bump the single stage is at the edge of lift-off (its tyre force
    # falls to within 0.1 kN of zero, or to zero for a few ms, depending on the last digits of
    # the integration); the double stage keeps a clear margin.
    single = by(results["bump"], config="single", surface="semi-prepared")
    double = by(results["bump"], config="double", surface="semi-prepared")
    assert not double["lift_off"] and double["tire_force_min"] > 1e3
    assert single["tire_force_min"] < 0.2 * double["tire_force_min"]


def test_transmissibility_double_stage_lower_at_large_amplitude(results):
    pk = {(p["config"], p["amplitude"]): p for p in results["sine_peaks"]}
    big = {c: pk[(c, 0.05)]["T_peak"] for c in ("single", "double")}
    small = {c: pk[(c, 0.02)]["T_peak"] for c in ("single", "double")}
    gain_big = 1.0 - big["double"] / big["single"]
    gain_small = 1.0 - small["double"] / small["single"]
    assert gain_big > 0.18
    # "at large amplitude": the advantage grows with the amplitude.
    assert gain_big > gain_small + 0.1
    # The double stage's resonance moves down with amplitude (softening second stage), the
    # single stage's does not (its gas spring only hardens as it jacks down).
    assert pk[("double", 0.05)]["f_peak"] < pk[("double", 0.02)]["f_peak"]
    assert pk[("single", 0.05)]["f_peak"] >= pk[("single", 0.02)]["f_peak"]
    assert conclusion(results, "transmissibility")["verdict"] == "holds"


def test_sine_settled(results):
    """The settling check on the reduced grid: every case within 1 % over its last 10 periods."""
    assert results["sine_settling"]["not_settled"] == []
    assert results["sine_settling"]["max_abs_change"] < 0.01
