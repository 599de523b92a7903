"""The co-simulation tests need the FMUs in target/fmu and the packages in target/ssp, which
scripts/cosim.sh builds before it runs pytest."""

import os

import pytest

from oleostrut import paths


def _need(path):
    if not os.path.exists(path):
        pytest.fail(f"{os.path.relpath(path, paths.ROOT)} is missing: run scripts/cosim.sh --test")
    return path


@pytest.fixture(scope="session")
def fmu():
    return lambda name: _need(os.path.join(paths.FMU_DIR, name))


@pytest.fixture(scope="session")
def ssp():
    return lambda name: _need(os.path.join(paths.SSP_DIR, name + ".ssp"))
