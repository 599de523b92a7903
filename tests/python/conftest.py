"""Fixtures of the FMPy tests: the built OleoStrut.fmu, its model description, an extracted copy."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# The metrics of MODEL.md §8 are shared with examples/landing.py.
sys.path.insert(0, os.path.join(ROOT, "examples"))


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
def model_description(fmu_path):
    import fmpy

    return fmpy.read_model_description(fmu_path)


@pytest.fixture(scope="session")
def variables(model_description) -> dict:
    """Model variables by name."""
    return {v.name: v for v in model_description.modelVariables}


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory) -> str:
    """The FMU extracted once; simulate_fmu and FMU2Slave accept the folder."""
    import fmpy

    return str(fmpy.extract(fmu_path, unzipdir=tmp_path_factory.mktemp("OleoStrut")))


@pytest.fixture(scope="session")
def params(model_description) -> dict:
    """Default parameter values (start values of the model description)."""
    import oleostrut_metrics as om

    return om.parameters(model_description)
