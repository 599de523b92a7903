"""Airframe.fmu through FMPy: validation, the exact solution, the error behaviour."""

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from oleostrut import fmu as driver

G = 9.80665


@pytest.mark.parametrize("name", ["Airframe.fmu", "OleoStrutI.fmu", "OleoStrut.fmu"])
def test_validates_without_problems(fmu, name):
    assert validate_fmu(fmu(name)) == []


def test_units_and_structured_names(fmu):
    md = read_model_description(fmu("Airframe.fmu"))
    assert md.variableNamingConvention == "structured"
    names = {v.name: v for v in md.modelVariables}
    for i in (1, 2, 3):
        assert names[f"gear[{i}].force"].causality == "input"
        assert names[f"gear[{i}].position"].unit == "m"
        assert names[f"gear[{i}].velocity"].unit == "m/s"
        assert names[f"gear[{i}].x"].causality == "parameter"
    assert all(v.unit for v in md.modelVariables if v.type == "Real")
    # Attachment motion has no direct feedthrough (no algebraic loop with the struts).
    outputs = {u.variable.name: u for u in md.outputs}
    assert outputs["gear[1].position"].dependencies == []


def test_constant_forces_give_the_closed_form(fmu):
    forces = (2.0e4, 3.0e4, 2.5e4)
    table = np.array(
        [(0.0,) + forces, (1.0,) + forces],
        dtype=[("time", float)] + [(f"gear[{i}].force", float) for i in (1, 2, 3)],
    )
    start = {"initial.pitch.angle": 0.02, "initial.roll.rate": 0.1}
    res = simulate_fmu(
        fmu("Airframe.fmu"),
        stop_time=0.2,
        output_interval=0.01,
        input=table,
        start_values=start,
        output=[
            "heave.position",
            "pitch.angle",
            "roll.angle",
            "gear[3].velocity",
            "energy.balance_error",
            "initial.heave",
        ],
    )
    t = res["time"]
    m, iyy, ixx = 8700.0, 45000.0, 8000.0
    x = np.array([3.5, -0.85, -0.85])
    y = np.array([0.0, -1.35, 1.35])
    f = np.array(forces)
    z0 = 1e-3 - min(x * 0.02)
    a_z = f.sum() / m - G / 3.0
    assert np.allclose(res["heave.position"], z0 - 3.05 * t + 0.5 * a_z * t**2, rtol=0, atol=1e-12)
    assert np.allclose(res["pitch.angle"], 0.02 + 0.5 * (x @ f) / iyy * t**2, atol=1e-13)
    roll = 0.1 * t + 0.5 * -(y @ f) / ixx * t**2
    assert np.allclose(res["roll.angle"], roll, atol=1e-13)
    v3 = -3.05 + a_z * t + x[2] * (x @ f) / iyy * t - y[2] * (0.1 - (y @ f) / ixx * t)
    assert np.allclose(res["gear[3].velocity"], v3, atol=1e-11)
    assert np.max(np.abs(res["energy.balance_error"])) < 1e-6
    assert res["initial.heave"][0] == pytest.approx(z0, abs=1e-15)


def _slave(path, name="a"):
    md = read_model_description(path)
    s = driver.slave(extract(path), md, name)
    return s, {v.name: v.valueReference for v in md.modelVariables}


def test_impossible_parameters_are_refused(fmu):
    s, vr = _slave(fmu("Airframe.fmu"))
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.setReal([vr["inertia.roll"]], [0.0])
    s.enterInitializationMode()
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        s.exitInitializationMode()
    s.freeInstance()


def test_attitude_beyond_the_small_angle_limit_is_discarded(fmu):
    s, vr = _slave(fmu("Airframe.fmu"))
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.setReal([vr["initial.pitch.rate"]], [2.0])  # 0.35 rad after 0.175 s
    s.enterInitializationMode()
    s.exitInitializationMode()
    from fmpy.fmi1 import FMICallException

    t, status = 0.0, 0
    while t < 0.5:
        try:
            s.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
        except FMICallException as e:
            status = e.status
            break
        t += 0.01
    assert status == 2  # fmi2Discard
    assert t == pytest.approx(0.17)  # the last step that stayed inside the limit ended here
    assert s.getReal([vr["pitch.angle"]])[0] <= 0.35  # the last good state is kept
    s.freeInstance()
