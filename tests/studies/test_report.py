"""The report command end to end on the reduced grid: every promised file, the progress lines,
the cross-check layout (validated with FMPy's own cross-check rules), and the driver against
FMPy's simulate_fmu."""

from __future__ import annotations

import base64
import json
import os
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from oleostrut import configurations, fmu, metrics
from oleostrut.studies import cli, config, crosscheck, scenarios

PROMISED = (
    [
        "summary.md",
        "summary.html",
        "metrics.json",
        "checks.csv",
        "checks_oscillation.png",
        "landing.csv",
        "landing_load_stroke.png",
        "landing_force_stroke.png",
        "landing_time.png",
        "bump.csv",
        "bump_loops.png",
        "bump_time.png",
        "transmissibility.csv",
        "transmissibility.png",
        "sine_stroke.png",
        "sine_example.png",
    ]
    + [
        f"timeseries/landing_{c}_lambda{lam}.csv"
        for c in ("single", "double")
        for lam in ("0.667", "1.000")
    ]
    + [
        f"timeseries/bump_{c}_{s}.csv"
        for c in ("single", "double")
        for s in ("paved", "semi-prepared", "unprepared")
    ]
)


def test_every_promised_file(quick_report):
    out = quick_report["out"]
    listed = quick_report["results"]["files"]
    assert sorted(listed) == sorted(PROMISED)
    for name in PROMISED:
        path = os.path.join(out, name)
        assert os.path.isfile(path) and os.path.getsize(path) > 100, name
        if name.endswith(".png"):
            with open(path, "rb") as f:
                assert f.read(8) == b"\x89PNG\r\n\x1a\n", name


def test_run_time_and_progress_lines(quick_report):
    res = quick_report["results"]
    n = res["run"]["cases"]
    # 4 landings + 6 bumps + 4 checks + 2 x 2 x 6 sine runs
    assert n == 4 + 6 + 4 + 2 * 2 * len(config.SINE_QUICK)
    lines = [s for s in quick_report["stdout"].splitlines() if re.match(r"\[\s*\d+/\d+\]", s)]
    assert len(lines) == n
    assert lines[-1].startswith(f"[{n}/{n}]")
    assert res["failures"] == []
    assert quick_report["wall"] < 120  # about 10 s here


def test_summary_states_every_conclusion_with_numbers(quick_report):
    res = quick_report["results"]
    with open(os.path.join(quick_report["out"], "summary.md")) as f:
        md = f.read()
    assert [c["id"] for c in res["conclusions"]] == [
        "landing",
        "paved",
        "large_bumps",
        "transmissibility",
    ]
    for c in res["conclusions"]:
        assert c["verdict"] in ("holds", "partly holds", "does not hold")
        assert c["paper"] in md and f"**{c['verdict']}**" in md
        assert re.search(r"\d\.\d{3}", c["detail"])  # with numbers
    for needle in ("peak load factor N_pk", "absorber efficiency", "ΔN_max", "peak T", "settling"):
        assert needle in md


def test_html_is_self_contained(quick_report):
    out = quick_report["out"]
    with open(os.path.join(out, "summary.html")) as f:
        page = f.read()
    pngs = [n for n in PROMISED if n.endswith(".png")]
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert len(images) == len(pngs)
    assert all(base64.b64decode(i)[:4] == b"\x89PNG" for i in images)
    assert 'src="http' not in page and "<link" not in page

    class Balance(HTMLParser):
        def __init__(self):
            super().__init__()
            self.stack, self.bad = [], []

        def handle_starttag(self, tag, attrs):
            if tag not in ("img", "meta", "br"):
                self.stack.append(tag)

        def handle_endtag(self, tag):
            if self.stack and self.stack[-1] == tag:
                self.stack.pop()
            else:
                self.bad.append(tag)

    b = Balance()
    b.feed(page)
    assert b.stack == [] and b.bad == []


def test_tables_and_series(quick_report):
    out = quick_report["out"]
    tr = np.genfromtxt(
        os.path.join(out, "transmissibility.csv"),
        delimiter=",",
        names=True,
        dtype=None,
        encoding="utf-8",
    )
    assert tr.size == 2 * 2 * len(config.SINE_QUICK)
    assert np.all(tr["T"] > 0)
    ts = np.genfromtxt(
        os.path.join(out, "timeseries", "landing_double_lambda0.667.csv"),
        delimiter=",",
        names=True,
        deletechars="",
    )
    assert ts.size == 1501 and np.allclose(np.diff(ts["time"]), 1e-3)  # §8.2: 1 ms time series
    for name in (
        "strut.stroke",
        "strut.stroke_rate",
        "strut.force",
        "tire.force",
        "gas.pressure",
        "strut.gas_force",
        "strut.hydraulic_force",
        "upper.position",
        "lower.velocity",
    ):
        assert name in ts.dtype.names
    bump = np.genfromtxt(
        os.path.join(out, "timeseries", "bump_single_unprepared.csv"),
        delimiter=",",
        names=True,
        deletechars="",
    )
    assert bump["road.height"].max() == pytest.approx(0.1128, rel=1e-3)


def test_crosscheck_layout(quick_report, fmu_path):
    """The FMI cross-check files, validated by FMPy's cross-check rules and re-simulated with
    fmpy.simulate_fmu over the ref.opt experiment."""
    import fmpy
    from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu
    from fmpy.util import read_ref_opt_file

    md = fmpy.read_model_description(fmu_path)
    tool, version = crosscheck.tool_and_version(md)
    d = os.path.join(
        quick_report["crosscheck"], "fmus", "2.0", "cs", "linux64", tool, version, "OleoStrut"
    )
    for name in (
        "OleoStrut.fmu",
        "OleoStrut_ref.csv",
        "OleoStrut_ref.opt",
        "OleoStrut_in.csv",
        "README.md",
    ):
        assert os.path.isfile(os.path.join(d, name)), name
    assert validate_test_fmu(d) == []
    with open(os.path.join(d, "OleoStrut_ref.csv")) as f:
        header = f.readline().strip().split(",")
    assert header[0] == '"time"' and all(h.startswith('"') and h.endswith('"') for h in header)
    assert len(header) - 1 <= 10
    opts = read_ref_opt_file(os.path.join(d, "OleoStrut_ref.opt"))
    exp = md.defaultExperiment
    assert (opts["StartTime"], opts["StopTime"], opts["StepSize"], opts["RelTol"]) == (
        float(exp.startTime),
        float(exp.stopTime),
        float(exp.stepSize),
        float(exp.tolerance),
    )
    ref = read_csv(os.path.join(d, "OleoStrut_ref.csv"))
    assert ref["time"][0] == opts["StartTime"] and ref["time"][-1] == pytest.approx(
        opts["StopTime"]
    )
    res = fmpy.simulate_fmu(
        os.path.join(d, "OleoStrut.fmu"),
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=opts["StepSize"],
        relative_tolerance=opts["RelTol"],
        output=list(ref.dtype.names[1:]),
    )
    # (fmpy.cross_check.validate_result would need scipy; the comparison below is stricter.)
    assert res["time"][0] == ref["time"][0] and res["time"][-1] == pytest.approx(ref["time"][-1])
    assert res.size == ref.size
    for name in ref.dtype.names[1:]:  # the same FMU and steps: the same numbers
        scale = np.max(np.abs(ref[name])) or 1.0
        assert np.max(np.abs(res[name] - ref[name])) < 1e-9 * scale, name
    inp = read_csv(os.path.join(d, "OleoStrut_in.csv"))
    assert set(inp.dtype.names[1:]) == {
        "road.height",
        "road.rate",
        "attachment.position",
        "attachment.velocity",
    }
    assert all(np.all(inp[n] == 0.0) for n in inp.dtype.names[1:])


def test_driver_agrees_with_fmpy_simulate_fmu(model, fmu_path):
    """The explicit loop (road set analytically, with input derivatives) against FMPy's
    simulate_fmu with a 1 ms input table of the same bump: the same peak load factor within
    0.2 % (the table is interpolated linearly and its rate held)."""
    import fmpy

    case = scenarios.bump_cases(["double"], {})[1]  # semi-prepared
    mine = fmu.simulate(model, case).data
    t = case.grid()
    z, zd, _ = case.road.profile(t)
    table = np.zeros(t.size, dtype=[("time", float), ("road.height", float), ("road.rate", float)])
    table["time"], table["road.height"], table["road.rate"] = t, z, zd
    theirs = fmpy.simulate_fmu(
        fmu_path,
        stop_time=case.stop_time,
        output_interval=case.step,
        input=table,
        start_values=case.start_values,
        output=["strut.force", "strut.stroke"],
    )
    assert theirs["strut.force"].max() == pytest.approx(mine["strut.force"].max(), rel=2e-3)
    assert theirs["strut.stroke"].max() == pytest.approx(mine["strut.stroke"].max(), rel=2e-3)


def test_sine_step_convergence(model):
    """Period/400 is converged: halving the communication step changes T by < 0.2 % at the
    most nonlinear point of the grid (single stage, 50 mm, 1.5 Hz, wheel hopping)."""
    import dataclasses

    vals = []
    for spp in (400, 800):
        st = dataclasses.replace(config.FULL.sine, steps_per_period=spp)
        c = scenarios.sine_case("single", 0.05, 1.5, configurations.SINGLE_STAGE, st)
        d = fmu.simulate(model, c).data
        vals.append(metrics.transmissibility(d, 0.05, 1.5, c.meta["settling_periods"])["T"])
    assert vals[0] == pytest.approx(vals[1], rel=2e-3)


def test_overrides_reach_the_fmu(fmu_path, params, tmp_path, capsys):
    """--set changes the parameter of the runs (here the double stage's pre-charge: a new static
    stroke, checked against the gas law), and an unknown name is refused."""
    out = tmp_path / "r"
    rc = cli.main(
        [
            "--studies",
            "checks",
            "--configs",
            "double",
            "--set",
            "double:gas.primary.pressure=4.2e6",
            "--fmu",
            fmu_path,
            "--out",
            str(out),
            "--no-crosscheck",
            "--jobs",
            "1",
        ]
    )
    assert rc == 0
    res = json.loads((out / "metrics.json").read_text())
    assert res["run"]["overrides"] == {"double": {"gas.primary.pressure": 4.2e6}}
    e = res["checks"]["double"]
    n, A = params["gas.polytropic_exponent"], params["strut.area_pneumatic"]
    p_s = params["ambient_pressure"] + params["upper.mass"] * params["gravity"] / A
    v10 = configurations.DOUBLE_STAGE["gas.primary.volume"]
    s_s = (v10 - v10 * (4.2e6 / p_s) ** (1 / n)) / A
    assert e["fmu"]["static_stroke"] == pytest.approx(s_s, rel=1e-7)
    assert (
        cli.main(
            [
                "--studies",
                "checks",
                "--set",
                "no.such.parameter=1",
                "--fmu",
                fmu_path,
                "--out",
                str(out),
                "--no-crosscheck",
            ]
        )
        == 2
    )
    assert "unknown variable" in capsys.readouterr().err
