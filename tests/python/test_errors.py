"""Error paths through FMPy: bad inputs and unknown value references raise FMICallException with
fmi2Error, and the instance goes on with its last good state."""

from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from oleostrut import fmu

UNKNOWN_VR = 999_999


@pytest.fixture
def vr(variables):
    return {name: v.valueReference for name, v in variables.items()}


@pytest.fixture
def pair(unzipdir, model_description):
    """Two instances on the same landing: one is fed errors, the other is the reference."""
    messages = []
    victim = fmu.open_slave(unzipdir, model_description, name="victim", messages=messages)
    reference = fmu.open_slave(unzipdir, model_description, name="reference")
    yield victim, reference, messages
    for s in (victim, reference):
        s.terminate()
        s.freeInstance()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
def test_non_finite_road_height_is_refused_and_the_state_kept(pair, vr, bad):
    victim, reference, messages = pair
    outputs = [vr["strut.force"], vr["strut.stroke"], vr["tire.force"]]
    fmu.run_steps(victim, 0, 100, [])
    fmu.run_steps(reference, 0, 100, [])

    with pytest.raises(FMICallException) as info:
        victim.setReal([vr["road.height"]], [bad])
    assert info.value.status == fmi2Error
    assert any(status == fmi2Error for status, _, _ in messages), messages
    assert victim.getReal([vr["road.height"]]) == [0.0]

    # The victim continues exactly like the instance that never saw the bad value.
    assert fmu.run_steps(victim, 100, 200, outputs) == fmu.run_steps(reference, 100, 200, outputs)


def test_unknown_value_reference_raises(pair):
    victim, _, messages = pair
    with pytest.raises(FMICallException) as info:
        victim.getReal([UNKNOWN_VR])
    assert info.value.status == fmi2Error
    with pytest.raises(FMICallException) as info:
        victim.setReal([UNKNOWN_VR], [1.0])
    assert info.value.status == fmi2Error
    assert any(status == fmi2Error for status, _, _ in messages), messages
    fmu.run_steps(victim, 0, 10, [])  # still usable


def test_setting_an_output_raises(pair, vr):
    victim, _, _ = pair
    with pytest.raises(FMICallException) as info:
        victim.setReal([vr["strut.force"]], [1.0])
    assert info.value.status == fmi2Error


def test_bad_communication_step_raises_and_the_state_is_kept(pair, vr):
    victim, reference, _ = pair
    outputs = [vr["strut.force"], vr["strut.stroke"]]
    fmu.run_steps(victim, 0, 50, [])
    fmu.run_steps(reference, 0, 50, [])
    t = 50 * fmu.STEP
    for h in (0.0, -1e-3, math.nan):
        with pytest.raises(FMICallException):
            victim.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    with pytest.raises(FMICallException):  # not the instance's time
        victim.doStep(currentCommunicationPoint=t + 0.1, communicationStepSize=1e-3)
    assert fmu.run_steps(victim, 50, 100, outputs) == fmu.run_steps(reference, 50, 100, outputs)
