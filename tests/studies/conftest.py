"""Fixtures of the studies' tests: one end-to-end run of the report command on the reduced grid
(--quick) that the report and conclusion tests share (the FMU fixtures are tests/conftest.py's)."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest


@pytest.fixture(scope="session")
def quick_report(fmu_path, tmp_path_factory):
    """`oleostrut report --quick` run once, as CI runs it: (out dir, cross-check dir,
    metrics.json, stdout, wall time)."""
    base = tmp_path_factory.mktemp("quick")
    out, xc = base / "report", base / "crosscheck"
    t0 = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "oleostrut",
            "report",
            "--quick",
            "--fmu",
            fmu_path,
            "--out",
            str(out),
            "--crosscheck-dir",
            str(xc),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, (
        f"report command failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    )
    with open(out / "metrics.json") as f:
        results = json.load(f)
    return {
        "out": str(out),
        "crosscheck": str(xc),
        "results": results,
        "stdout": proc.stdout,
        "wall": wall,
    }


@pytest.fixture(scope="session")
def results(quick_report):
    return quick_report["results"]
