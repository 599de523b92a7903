"""OleoStrut.fmu in independent importers (issue 9 item 6; docs/oleostrut.md §19):

* FMPy with validate=True runs the default experiment (docs/oleostrut.md §8.2) to its end;
* fmi-sim (the rust-fmi project's simulator, crates.io; `scripts/setup.sh --importers` puts it in
  the tools cache, $OLEOSTRUT_TOOLS) runs the default experiment and the semi-prepared bump
  (§8.3) to the end, and its strut.force equals FMPy's to 1e-9 of the peak;
* fmu-manipulation-toolbox (PyPI, requirements.txt): `fmutool -check` passes, and a container of
  two OleoStrut instances with different sink speeds, run in FMPy, gives each instance's
  standalone result (to 1e-9 of the peak).

Every importer must complete the default experiment, and none may report a status above OK on
it (top-out and every other physical event complete with fmi2OK, docs/oleostrut.md §16.3).
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
from pathlib import Path

import fmpy
import numpy as np
import pytest

from oleostrut import paths, roads

ROOT = Path(__file__).resolve().parents[2]
# Where scripts/setup.sh --importers builds it (scripts/lib.sh exports OLEOSTRUT_TOOLS).
TOOLS = Path(
    os.environ.get("OLEOSTRUT_TOOLS")
    or Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "oleostrut" / "tools"
)
FMI_SIM = TOOLS / "bin" / "fmi-sim"
STEP = 1e-3
STOP = 1.5  # the DefaultExperiment
BUMP_STOP = 3.0
REL = 1e-9  # of the peak |strut.force|


STATIC = 2  # initial.condition: static equilibrium


def fmpy_run(
    path, start_values=None, input=None, stop=STOP, output=("strut.force",), categories=None
):
    """simulate_fmu with validate=True; returns (result, the FMI calls that returned a status above
    OK and the messages logged with one: a container returns OK for what its FMUs warned of).
    With `categories`, only messages logged under one of them count: a container also logs its
    own banners (with a status above OK), which say nothing about the FMUs inside it."""
    above_ok = []

    def call_logger(message):
        # FMPy logs "fmi2DoStep(...) -> Warning" for every call (a pointer for fmi2Instantiate).
        if "->" in message:
            status = message.rsplit("->", 1)[1].strip()
            if status.upper() in ("WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"):
                above_ok.append(message)

    def logger(env, instance, status, category, message):
        # What the FMU (or an FMU inside a container) logged with a status above OK.
        if status > 0 and (categories is None or category.decode() in categories):
            above_ok.append(f"logged status {status} [{category.decode()}]: {message.decode()}")

    result = fmpy.simulate_fmu(
        str(path),
        validate=True,
        stop_time=stop,
        output_interval=STEP,
        step_size=STEP,
        start_values=start_values or {},
        input=input,
        output=list(output),
        fmi_call_logger=call_logger,
        logger=logger,
    )
    return result, above_ok


def bump_input():
    t = np.arange(0.0, BUMP_STOP + STEP / 2, STEP)
    z, zd = np.array([roads.SEMI_PREPARED.at(x) for x in t]).T
    return t, z, zd


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return Path(paths.fmu_path())


@pytest.fixture(scope="module")
def fmpy_landing(fmu):
    return fmpy_run(fmu)


@pytest.fixture(scope="module")
def fmpy_bump(fmu):
    t, z, zd = bump_input()
    signals = np.array(
        list(zip(t, z, zd, strict=True)),
        dtype=[("time", float), ("road.height", float), ("road.rate", float)],
    )
    return fmpy_run(
        fmu,
        start_values={"initial.condition": STATIC, "lift_fraction": 0.0},
        input=signals,
        stop=BUMP_STOP,
    )


def assert_completes(t, stop, who):
    print(f"{who}: last time {t[-1]:.6f} s of {stop} s")
    assert t[-1] == pytest.approx(stop, abs=STEP / 2), f"{who} stopped early at {t[-1]}"


def assert_same_force(a, b, who):
    n = min(len(a), len(b))
    assert n > 0
    peak = np.max(np.abs(a[:n]))
    diff = np.max(np.abs(a[:n] - b[:n]))
    print(
        f"{who}: {n} points, max |difference| {diff:.3e} N, "
        f"bound {REL:g} x peak {peak:.6e} N = {REL * peak:.3e} N"
    )
    assert diff <= REL * peak


# -- FMPy ------------------------------------------------------------------------------------------


def test_fmpy_validates_and_completes_the_default_experiment(fmpy_landing):
    result, _ = fmpy_landing
    assert_completes(result["time"], STOP, "FMPy (validate=True)")


def test_fmpy_default_experiment_reports_nothing_above_ok(fmpy_landing):
    _, above_ok = fmpy_landing
    print(f"FMPy: calls with a status above OK: {above_ok[:5]} ({len(above_ok)})")
    assert above_ok == []


# -- fmi-sim ---------------------------------------------------------------------------------------


def fmi_sim(fmu, tmp_path, name, init=(), input_rows=None, stop=STOP, interface="co-simulation"):
    """fmi-sim's `interface` command (co-simulation or model-exchange)."""
    if not FMI_SIM.exists():
        pytest.skip(f"no {FMI_SIM}: run scripts/setup.sh --importers (cargo install fmi-sim)")
    out = tmp_path / f"{name}.csv"
    cmd = [str(FMI_SIM), "--model", str(fmu), "-o", str(out)]
    if input_rows is not None:
        inp = tmp_path / f"{name}-input.csv"
        with open(inp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time", "road.height", "road.rate"])
            w.writerows(
                (repr(float(a)), repr(float(b)), repr(float(c)))
                for a, b, c in zip(*input_rows, strict=True)
            )
        cmd[3:3] = ["-i", str(inp)]
    # --output-interval is the communication step (--step is ignored in co-simulation);
    # -n 0: a row at every step.
    cmd += [interface, "--output-interval", repr(STEP), "-n", "0", "-f", repr(stop)]
    for kv in init:
        cmd += ["--init-values", kv]
    run = subprocess.run(
        cmd, capture_output=True, text=True, timeout=300, env={**os.environ, "RUST_LOG": "warn"}
    )
    print(" ".join(cmd))
    print(run.stderr[-3000:])
    assert run.returncode == 0, f"fmi-sim failed: {run.stderr[-2000:]}"
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.strip().strip('"') for h in rows[0]]
    # Boolean outputs are written as true/false.
    value = {"true": 1.0, "false": 0.0}
    data = np.array(
        [[value[x] if x in value else float(x) for x in r] for r in rows[1:] if r], dtype=float
    )
    return {h: data[:, i] for i, h in enumerate(header)}, run.stderr


def test_fmi_sim_default_experiment_equals_fmpy(fmu, tmp_path, fmpy_landing):
    sim, _ = fmi_sim(fmu, tmp_path, "landing")
    assert_completes(sim["time"], STOP, "fmi-sim")
    ref, _ = fmpy_landing
    assert np.allclose(sim["time"][: len(ref)], ref["time"][: len(sim["time"])], atol=1e-9)
    assert_same_force(ref["strut.force"], sim["strut.force"], "fmi-sim vs FMPy, default landing")


def test_fmi_sim_bump_equals_fmpy(fmu, tmp_path, fmpy_bump):
    sim, _ = fmi_sim(
        fmu,
        tmp_path,
        "bump",
        init=("initial.condition=2", "lift_fraction=0"),
        input_rows=bump_input(),
        stop=BUMP_STOP,
    )
    assert_completes(sim["time"], BUMP_STOP, "fmi-sim bump")
    ref, _ = fmpy_bump
    assert_same_force(ref["strut.force"], sim["strut.force"], "fmi-sim vs FMPy, semi-prepared bump")


# -- fmu-manipulation-toolbox ----------------------------------------------------------------------


def toolbox(name):
    exe = shutil.which(name, path=str(ROOT / ".venv" / "bin")) or shutil.which(name)
    if exe is None:
        pytest.skip(
            f"no {name}: scripts/setup.sh installs fmu-manipulation-toolbox (requirements.txt)"
        )
    return exe


def test_fmutool_check_passes(fmu):
    run = subprocess.run(
        [toolbox("fmutool"), "-input", str(fmu), "-check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    text = run.stdout + run.stderr
    print(text[-2000:])
    assert run.returncode == 0
    assert "compliant with FMI-2.0" in text and "No semantic error" in text
    assert "ERROR" not in text


SINKS = {"strut_a": 3.05, "strut_b": 2.0}


@pytest.fixture(scope="module")
def container(fmu, tmp_path_factory):
    exe = toolbox("fmucontainer")
    work = tmp_path_factory.mktemp("container")
    for name in SINKS:
        shutil.copy(fmu, work / f"{name}.fmu")
    import json

    (work / "two.json").write_text(
        json.dumps(
            {
                "name": "TwoStruts.fmu",
                "step_size": STEP,
                "auto_link": False,
                "auto_input": False,
                "auto_output": False,
                "fmu": [f"{n}.fmu" for n in SINKS],
                "output": [[f"{n}.fmu", "strut.force", f"{n}_force"] for n in SINKS],
                "start": [[f"{n}.fmu", "initial.sink_speed", repr(v)] for n, v in SINKS.items()],
            }
        )
    )
    run = subprocess.run(
        [exe, "-container", "two.json", "-fmu-directory", str(work)],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=300,
    )
    print(run.stdout[-1500:], run.stderr[-1500:])
    assert run.returncode == 0 and (work / "TwoStruts.fmu").exists()
    # OleoStrut's own messages carry one of its declared log categories.
    ours = {c.name for c in fmpy.read_model_description(str(fmu)).logCategories}
    return fmpy_run(work / "TwoStruts.fmu", output=[f"{n}_force" for n in SINKS], categories=ours)


def test_container_of_two_struts_gives_each_standalone_result(fmu, container):
    result, _ = container
    assert_completes(result["time"], STOP, "fmu-manipulation-toolbox container in FMPy")
    for name, sink in SINKS.items():
        alone, _ = fmpy_run(fmu, start_values={"initial.sink_speed": sink})
        assert_same_force(
            alone["strut.force"],
            result[f"{name}_force"],
            f"container {name} (sink {sink} m/s) vs standalone",
        )


def test_container_default_experiment_reports_nothing_above_ok(container):
    _, above_ok = container
    print(f"container: calls with a status above OK: {above_ok[:5]} ({len(above_ok)})")
    assert above_ok == []
