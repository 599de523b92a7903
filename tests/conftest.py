"""Fixtures shared by the pytest suites (tests/python, tests/studies, tests/cosim): the built
OleoStrut.fmu, its model description and variables, an extracted copy, its default parameters."""

from __future__ import annotations

import ctypes

import fmpy
import pytest
from fmpy.fmi1 import printLogMessage
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy

from oleostrut import configurations, fmu, paths

# FMPy's native logger proxy keeps ONE global pointer to the last Python logger registered with it
# (fmpy.logging.addLoggerProxy), and every FMU instantiated with FMPy's default callbacks logs
# through that pointer. simulate_fmu(logger=...) registers a ctypes thunk that is freed when the
# simulation ends, so the next FMU that logs with the default callbacks (a refused GUID, say)
# jumps into freed memory. After each test the proxy is pointed back at FMPy's own printer, held
# by this module for the whole session.
# (addLoggerProxy also replaces the struct's logger by the proxy: it is set again before each call.)
_PRINTER = fmi2CallbackLoggerTYPE(printLogMessage)
_DEFAULT_LOGGING = fmi2CallbackFunctions()


@pytest.fixture(autouse=True)
def _fmpy_logger_proxy_restored():
    yield
    _DEFAULT_LOGGING.logger = _PRINTER
    addLoggerProxy(ctypes.byref(_DEFAULT_LOGGING))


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
