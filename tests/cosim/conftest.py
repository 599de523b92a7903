"""The co-simulation tests need the FMUs in target/fmu and the packages in target/ssp, which
scripts/cosim.sh builds before it runs pytest."""

import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path[:0] = [os.path.join(ROOT, "cosim"), os.path.join(ROOT, "ssp")]
FMU_DIR = os.path.join(ROOT, "target", "fmu")
SSP_DIR = os.path.join(ROOT, "target", "ssp")


def _need(path):
    if not os.path.exists(path):
        pytest.fail("%s is missing: run scripts/cosim.sh --test" % os.path.relpath(path, ROOT))
    return path


@pytest.fixture(scope="session")
def fmu():
    return lambda name: _need(os.path.join(FMU_DIR, name))


@pytest.fixture(scope="session")
def ssp():
    return lambda name: _need(os.path.join(SSP_DIR, name + ".ssp"))
