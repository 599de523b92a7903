"""Each certification case equals the same case run directly through the FMU: FMPy's
simulate_fmu over the whole 1.5 s landing at 1 ms, its figures taken by metrics.landing_metrics
(docs/oleostrut.md §8.2), for the lift-direct limit drop, the effective-mass drop of the row's
W_e and the reserve-energy drop; and the command end to end on the quick matrix."""

from __future__ import annotations

import math
import os

import fmpy
import pyarrow.parquet as pq
import pytest

from oleostrut import metrics
from oleostrut.workbench import certify, drops, temperature

OUTPUTS = list(drops.REALS) + list(drops.BOOLS)


@pytest.mark.parametrize("index", [0, 5, 11])
def test_case_equals_direct_run(runner, unzipdir, params, quick_matrix, index):
    case = quick_matrix.cases[index]
    row = certify.evaluate(runner, case)
    charge = temperature.charge_at(case.charge(), case.temperature, case.servicing_temperature)
    g = params["gravity"]
    v0 = math.sqrt(2 * g * case.drop_height)

    def figures(weight, speed, lift):
        values = drops.landing_values(charge, weight, speed, lift)
        res = fmpy.simulate_fmu(
            unzipdir,
            stop_time=1.5,
            output_interval=1e-3,
            start_values=values,
            output=OUTPUTS,
            relative_tolerance=1e-6,
        )
        p = {**params, **{k: float(x) for k, x in values.items()}}
        m = metrics.landing_metrics(res, p)
        m["stroke_margin"] = p["strut.stroke_max"] - m["stroke_peak"]
        return m

    rel = dict(rel=1e-9, abs=1e-12)
    lim = figures(case.weight, v0, case.lift)
    assert row["sink_speed"] == pytest.approx(v0, rel=1e-15)
    assert row["strut_force_peak"] == pytest.approx(lim["force_peak"], **rel)
    assert row["tire_force_peak"] == pytest.approx(lim["tire_force_peak"], **rel)
    assert row["stroke_peak"] == pytest.approx(lim["stroke_peak"], **rel)
    assert row["efficiency"] == pytest.approx(lim["efficiency"], **rel)
    assert row["n_direct"] == pytest.approx(lim["accel_peak"] / g + 1, **rel)
    # n_direct = F_pk / (W g) + lambda up to the friction-free force balance of the upper mass.
    assert row["n_direct"] == pytest.approx(lim["load_factor_peak"] + case.lift, rel=1e-3)

    w_e = row["effective_mass"]
    h, lam, d = case.drop_height, case.lift, row["travel"]
    assert w_e == pytest.approx(case.weight * (h + (1 - lam) * d) / (h + d), rel=1e-12)
    eff = figures(w_e, v0, 0.0)
    n_j = eff["accel_peak"] / g + 1
    assert row["n_j"] == pytest.approx(n_j, **rel)
    assert row["n_725"] == pytest.approx(n_j * w_e / case.weight + lam, **rel)

    res = figures(case.weight, math.sqrt(2 * g * 1.5 * h), min(1.5 * lam, 1.0))
    assert row["reserve_stroke_peak"] == pytest.approx(res["stroke_peak"], **rel)
    assert row["reserve_stroke_margin"] == pytest.approx(res["stroke_margin"], **rel)
    assert row["reserve_strut_force_peak"] == pytest.approx(res["force_peak"], **rel)
    c = case.criteria
    assert row["passed"] == (
        max(row["n_725"], row["n_direct"]) <= c.limit_load_factor
        and row["stroke_margin"] >= c.limit_stroke_margin
        and row["reserve_stroke_margin"] >= c.reserve_stroke_margin
    )


def test_certify_quick_command(fmu_path, tmp_path, quick_matrix, ssp_dir):
    """``oleostrut certify --quick`` on a local cluster: every file, one row per case; a second
    run resumes with nothing to do."""
    out = str(tmp_path / "certify")
    assert certify.main(["--quick", "--out", out, "--fmu", fmu_path, "--workers", "2"]) == 0
    for name in ("certify.parquet", "certify.csv", "certify.md", "certify.html"):
        assert os.path.getsize(os.path.join(out, name)) > 0
    table = pq.read_table(os.path.join(out, "certify.parquet"))
    every = quick_matrix.all_cases
    assert table.num_rows == len(every) == len(quick_matrix.cases) + 3
    assert sorted(table.column("id").to_pylist()) == sorted(c.id for c in every)
    assert not any(table.column("error").to_pylist())
    html = open(os.path.join(out, "certify.html")).read()
    assert "Airframe cases" in html
    assert html.count("data:image/png;base64,") == 2
    parts = sorted(os.listdir(os.path.join(out, "parts")))
    assert certify.main(["--quick", "--out", out, "--fmu", fmu_path, "--workers", "1"]) == 0
    assert sorted(os.listdir(os.path.join(out, "parts"))) == parts


def test_airframe_case_equals_master_run(ssp_dir):
    """An airframe case on the worker's reused System (run twice: the second after fmi2Reset)
    equals a fresh run of the package through the FMPy master with the same values."""
    import numpy as np

    from oleostrut.cosim.example import record_list
    from oleostrut.cosim.master import System
    from oleostrut.workbench import airframe

    case = airframe.AirframeCase("landing-rolled", 2.5, 0.5, -20.0, stop_time=0.6)
    airframe.evaluate(None, airframe.AirframeCase("landing-rolled", 3.05, 2 / 3, 15.0))
    row = airframe.evaluate(None, case)
    with System(os.path.join(ssp_dir, "landing-rolled.ssp")) as s:
        for name, c in s.components.items():
            if name == "airframe":
                c.parameters += [("lift_fraction", 0.5), ("initial.sink_speed", 2.5)]
            else:
                c.parameters += list(airframe.strut_charge(name, case).items())
        r = s.run(0.6, 1e-3, derivatives=True, record=record_list())
    assert row["load_factor_peak"] == np.max(r["airframe.load_factor"])
    for gear in ("nose", "left", "right"):
        assert row[f"{gear}.strut_force_peak"] == np.max(r[f"{gear}.strut.force"])
        assert row[f"{gear}.stroke_peak"] == np.max(r[f"{gear}.strut.stroke"])
    # The temperature reached the struts: a cold charge strokes further.
    warm = airframe.evaluate(None, airframe.AirframeCase("landing-rolled", 2.5, 0.5, 40.0,
                                                          stop_time=0.6))  # fmt: skip
    assert row["left.stroke_peak"] > warm["left.stroke_peak"]
