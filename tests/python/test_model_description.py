"""OleoStrut.fmu as FMPy reads it: validation, variables and units (docs/oleostrut.md §12), GUID,
experiment."""

from __future__ import annotations

import fmpy
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

# docs/oleostrut.md §12. Real parameters: name -> (unit, default); all fixed, defaults at full
# precision.
P, FIXED = "parameter", "fixed"
PARAMETERS = {
    "gravity": ("m/s2", 9.80665),
    "ambient_pressure": ("Pa", 101325.0),
    "upper.mass": ("kg", 3500.0),
    "lower.mass": ("kg", 60.0),
    "tire.stiffness": ("N/m", 1.2e6),
    "tire.damping": ("N.s/m", 1000.0),
    "strut.stroke_max": ("m", 0.3),
    "strut.area_pneumatic": ("m2", 5.026548245743669e-3),
    "strut.area_hydraulic": ("m2", 5.026548245743669e-3),
    "gas.polytropic_exponent": ("1", 1.1),
    "gas.primary.volume": ("m3", 8.545132017764238e-4),
    "gas.primary.pressure": ("Pa", 3865646.1642102827),
    "gas.secondary.volume": ("m3", 7.539822368615503e-4),
    "gas.secondary.pressure": ("Pa", 8295403.319028711),
    "oil.density": ("kg/m3", 850.0),
    "oil.kinematic_viscosity": ("m2/s", 1.6e-5),
    "orifice.diameter": ("m", 5.5e-3),
    "orifice.length": ("m", 0.01),
    "friction.force": ("N", 300.0),
    "friction.velocity_scale": ("m/s", 1e-3),
    "stop.stiffness": ("N/m", 1e8),
    "stop.damping": ("N.s/m2", 5e8),
    "initial.sink_speed": ("m/s", 3.05),
}
INTEGERS = {"orifice.count_compression": 4, "orifice.count_extension": 1}
ENUMERATIONS = {
    "coupling": (1, {"standalone": 1, "attachment": 2}),
    "initial.condition": (1, {"touchdown": 1, "static": 2}),
}
INPUTS = {
    "road.height": "m",
    "road.rate": "m/s",
    "attachment.position": "m",
    "attachment.velocity": "m/s",
}
OUTPUTS = {
    "strut.force": "N",
    "strut.stroke": "m",
    "strut.stroke_rate": "m/s",
    "strut.gas_force": "N",
    "strut.hydraulic_force": "N",
    "strut.friction_force": "N",
    "strut.stop_force": "N",
    "gas.pressure": "Pa",
    "tire.force": "N",
    "tire.deflection": "m",
    "upper.position": "m",
    "upper.velocity": "m/s",
    "upper.acceleration": "m/s2",
    "lower.position": "m",
    "lower.velocity": "m/s",
    "load_factor": "1",
    "energy.hydraulic": "J",
    "energy.friction": "J",
    "energy.road_work": "J",
    "energy.balance_error": "J",
}
BOOLEAN_OUTPUTS = ["gas.secondary_active", "tire.in_contact"]
CALCULATED = {
    "strut.breakover_stroke": "m",
    "strut.static_stroke": "m",
    "strut.static_stiffness": "N/m",
}
# Display units that engineers expect (docs/oleostrut.md §12: mm, kN, bar, MPa).
DISPLAY = {
    "strut.force": ("kN",),
    "strut.stroke": ("mm",),
    "gas.pressure": ("MPa", "bar"),
    "tire.force": ("kN",),
    "strut.gas_force": ("kN",),
}


def test_validate_fmu_finds_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_identity_and_capabilities(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    assert md.modelName == "OleoStrut"
    assert md.variableNamingConvention == "structured"
    # Model Exchange beside Co-Simulation, same identifier (docs/oleostrut.md §16.7).
    assert md.modelExchange.modelIdentifier == "OleoStrut"
    assert md.numberOfEventIndicators == 5
    assert md.modelExchange.canGetAndSetFMUstate and md.modelExchange.canSerializeFMUstate
    cs = md.coSimulation
    assert cs.modelIdentifier == "OleoStrut"
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate
    assert cs.canInterpolateInputs
    assert int(cs.maxOutputDerivativeOrder) == 1
    assert not cs.canBeInstantiatedOnlyOncePerProcess


def test_default_experiment(model_description):
    exp = model_description.defaultExperiment
    assert float(exp.startTime) == 0.0
    assert float(exp.stopTime) == 1.5
    assert float(exp.stepSize) == 1e-3
    assert float(exp.tolerance) == 1e-6


def test_parameters_have_the_design_defaults(variables):
    for name, (unit, default) in PARAMETERS.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability) == ("Real", P, FIXED), name
        assert v.unit == unit, name
        assert float(v.start) == default, name
    lift = variables["lift_fraction"]
    assert (lift.causality, lift.variability) == (P, "tunable")
    assert float(lift.start) == pytest.approx(2 / 3, rel=1e-15)
    for name, default in INTEGERS.items():
        v = variables[name]
        assert (v.type, v.causality, int(v.start)) == ("Integer", P, default), name
        assert int(v.min) >= 1, name


def test_enumerations(variables):
    for name, (default, items) in ENUMERATIONS.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability) == ("Enumeration", P, FIXED), name
        assert int(v.start) == default
        assert {i.name: int(i.value) for i in v.declaredType.items} == items, name


def test_inputs_outputs_and_calculated_parameters(variables):
    for name, unit in INPUTS.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability, v.unit) == (
            "Real",
            "input",
            "continuous",
            unit,
        ), name
        assert float(v.start) == 0.0
    for name, unit in OUTPUTS.items():
        v = variables[name]
        assert (v.type, v.causality, v.unit) == ("Real", "output", unit), name
    for name in BOOLEAN_OUTPUTS:
        v = variables[name]
        assert (v.type, v.causality) == ("Boolean", "output"), name
    for name, unit in CALCULATED.items():
        v = variables[name]
        assert (v.type, v.causality, v.variability, v.unit) == (
            "Real",
            "calculatedParameter",
            FIXED,
            unit,
        )


def test_units_and_display_units(model_description, variables):
    units = {u.name: u for u in model_description.unitDefinitions}
    for v in variables.values():
        if v.type == "Real":
            assert v.unit in units, f"{v.name}: unit {v.unit!r} is not in UnitDefinitions"
            assert v.description, f"{v.name} has no description"
            if v.displayUnit:
                assert v.displayUnit in [d.name for d in units[v.unit].displayUnits], v.name
    for name, display in DISPLAY.items():
        assert variables[name].displayUnit in display, name
    kn = {d.name: d for d in units["N"].displayUnits}["kN"]
    assert float(kn.factor) == pytest.approx(1e-3) and float(kn.offset) == 0.0
    assert (units["N"].baseUnit.kg, units["N"].baseUnit.m, units["N"].baseUnit.s) == (1, 1, -2)
    assert (units["Pa"].baseUnit.kg, units["Pa"].baseUnit.m, units["Pa"].baseUnit.s) == (1, -1, -2)


def test_model_structure_lists_every_output(model_description, variables):
    outputs = {u.variable.name for u in model_description.outputs}
    assert outputs == set(OUTPUTS) | set(BOOLEAN_OUTPUTS)


def test_guid_is_the_one_the_binary_expects(model_description, unzipdir):
    """fmi2Instantiate accepts the GUID of the packaged modelDescription.xml and refuses another."""
    guid = model_description.guid
    assert guid and guid == guid.strip()
    ok = FMU2Slave(
        guid=guid, unzipDirectory=unzipdir, modelIdentifier="OleoStrut", instanceName="guid_ok"
    )
    ok.instantiate()
    ok.freeInstance()
    wrong = guid[:-2] + ("0" if guid[-2] != "0" else "1") + guid[-1]
    bad = FMU2Slave(
        guid=wrong, unzipDirectory=unzipdir, modelIdentifier="OleoStrut", instanceName="guid_bad"
    )
    with pytest.raises(Exception, match="instantiate"):
        bad.instantiate()
    bad.freeLibrary()


def test_fmu_archive_layout(fmu_path):
    import zipfile

    with zipfile.ZipFile(fmu_path) as z:
        names = z.namelist()
    assert "modelDescription.xml" in names
    assert "binaries/linux64/OleoStrut.so" in names
    assert "documentation/index.html" in names
    assert not any("\\" in n for n in names)
    assert "linux64" in fmpy.supported_platforms(fmu_path)
