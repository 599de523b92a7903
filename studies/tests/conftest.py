"""Fixtures of the studies' tests: the built FMU, an extracted model, and one end-to-end run of
the report command on the reduced grid (--quick) that the report and conclusion tests share."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

STUDIES = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROOT = os.path.dirname(STUDIES)
sys.path.insert(0, STUDIES)


@pytest.fixture(scope="session")
def fmu_path() -> str:
    """target/fmu/OleoStrut.fmu ($OLEOSTRUT_FMU overrides), built by scripts/build-fmu.sh if missing."""
    path = os.environ.get("OLEOSTRUT_FMU") or os.path.join(ROOT, "target", "fmu", "OleoStrut.fmu")
    if not os.path.isfile(path):
        subprocess.run(["bash", os.path.join(ROOT, "scripts", "build-fmu.sh")], check=True,
                       stdout=subprocess.DEVNULL)
    assert os.path.isfile(path), f"{path} was not built"
    return path


@pytest.fixture(scope="session")
def model(fmu_path):
    from oleostrut_studies import fmu

    m = fmu.Model(fmu_path)
    yield m
    m.close()


@pytest.fixture(scope="session")
def quick_report(fmu_path, tmp_path_factory):
    """`python -m oleostrut_studies --quick` run once, as CI runs it: (out dir, cross-check dir,
    metrics.json, stdout, wall time)."""
    base = tmp_path_factory.mktemp("quick")
    out, xc = base / "report", base / "crosscheck"
    env = dict(os.environ, PYTHONPATH=STUDIES + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "oleostrut_studies", "--quick", "--fmu", fmu_path,
                           "--out", str(out), "--crosscheck-dir", str(xc)],
                          env=env, capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, f"report command failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    with open(out / "metrics.json") as f:
        results = json.load(f)
    return {"out": str(out), "crosscheck": str(xc), "results": results, "stdout": proc.stdout, "wall": wall}


@pytest.fixture(scope="session")
def results(quick_report):
    return quick_report["results"]
