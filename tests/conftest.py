"""Fixtures shared by the pytest suites (tests/python, tests/studies, tests/cosim): the built
OleoStrut.fmu, its model description and variables, an extracted copy, its default parameters."""

from __future__ import annotations

import fmpy
import pytest

from oleostrut import configurations, fmu, paths


@pytest.fixture(scope="session")
def fmu_path() -> str:
    """target/fmu/OleoStrut.fmu ($OLEOSTRUT_FMU overrides), built by scripts/build-fmu.sh if
    missing."""
    return paths.fmu_path()


@pytest.fixture(scope="session")
def model_description(fmu_path):
    return fmpy.read_model_description(fmu_path)


@pytest.fixture(scope="session")
def variables(model_description) -> dict:
    """Model variables by name."""
    return {v.name: v for v in model_description.modelVariables}


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory) -> str:
    """The FMU extracted once; simulate_fmu and FMU2Slave accept the folder."""
    return str(fmpy.extract(fmu_path, unzipdir=tmp_path_factory.mktemp("OleoStrut")))


@pytest.fixture(scope="session")
def params(model_description) -> dict:
    """Default parameter values (start values of the model description)."""
    return configurations.parameters(model_description)


@pytest.fixture(scope="session")
def model(fmu_path):
    """The FMU as the studies' driver opens it (fmu.Model)."""
    m = fmu.Model(fmu_path)
    yield m
    m.close()
