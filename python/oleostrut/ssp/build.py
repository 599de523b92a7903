"""Builds the coupled landing-gear system as SSP 1.0 packages and validates them.

Each package is a zip with SystemStructure.ssd at the root and the FMUs under resources/:

    resources/Airframe.fmu    one instance, "airframe"
    resources/OleoStrutI.fmu  three instances, "nose", "left", "right" (attachment mode);
                              OleoStrut with Integer-typed enumerations (see STRUT_FMU)

Connections per gear i (airframe attachment index of GEARS):
    airframe.gear[i].position -> strut.attachment.position
    airframe.gear[i].velocity -> strut.attachment.velocity
    strut.strut.force         -> airframe.gear[i].force

Parameters are inline ParameterBindings (ssd:ParameterValues/ssv:ParameterSet, named after the
scenario, which is also the name of the parameter set Ecos applies at init). The road inputs
road.height/road.rate of each strut are left unconnected (flat road, start value 0); the bump
scenario drives those of one gear from the master (oleostrut.cosim.ecos, oleostrut.cosim.master).

The SSD is written with xml.etree and validated against the SSP 1.0 XML schemas that FMPy
ships, then checked against the FMUs' model descriptions (every connector and parameter exists
with the right causality and type, every input is driven at most once).

    oleostrut ssp [--fmu-dir target/fmu] [--out target/ssp]
"""

import io
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile

from fmpy import extract, read_model_description
from lxml import etree

from .. import configurations, fmu, paths
from .system import GEARS, SCENARIOS, Scenario, strut_parameters

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)

FMU_TYPE = "application/x-fmu-sharedlibrary"
#: The strut FMU in the packages: OleoStrut with `coupling`/`initial.condition` declared as
#: Integer (the Ecos variant OleoStrutI), because Ecos 0.7.2 drops Enumeration variables and
#: could not set them. Same physics and binary code as OleoStrut.fmu; FMPy runs either
#: (oleostrut.cosim.master).
STRUT_FMU = "OleoStrutI.fmu"
AIRFRAME = "airframe"

#: SI units used by connectors and parameters: name -> base-unit exponents
UNITS = {
    "N": {"kg": 1, "m": 1, "s": -2},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "kg": {"kg": 1},
    "rad": {"rad": 1},
    "1": {},
}


def q(prefix, tag):
    return f"{{{NS[prefix]}}}{tag}"


def _real(value):
    return repr(float(value))


# ----------------------------------------------------------------------------------------------
# Model descriptions of the FMUs (FMPy's reader)


def model_variables(path):
    md = read_model_description(path, validate=False)
    return {v.name: v for v in md.modelVariables}


# ----------------------------------------------------------------------------------------------
# Values that depend on the strut model (evaluated through the FMU itself)


def strut_probe(path, parameters, outputs, inputs=None):
    """Initial outputs of one OleoStrut instance with these parameters (after initialization)."""
    md = read_model_description(path, validate=False)
    variables = {v.name: v for v in md.modelVariables}
    unzipdir = extract(path)
    try:
        s = fmu.open_slave(
            unzipdir, md, "probe", start_values=parameters, inputs=inputs, tolerance=None
        )
        try:
            values = {n: s.getReal([variables[n].valueReference])[0] for n in outputs}
            s.terminate()
        finally:
            s.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    return values


def static_trim(strut_fmu, airframe_vars, scenario):
    """Airframe attitude and clearance for static equilibrium on the struts (no lift).

    Each strut carries its upper-mass share: stroke s_s (`strut.static_stroke`,
    docs/oleostrut.md §8.1) and tyre deflection (M_U + M_L) g / k_t, so its attachment point sits
    at y_A = -delta - s_s. The airframe's static loads equal those shares (checked by the Airframe
    tests for the default geometry), so pitching the airframe to put each attachment point at
    its y_A is an equilibrium of the coupled system.
    """
    md = read_model_description(strut_fmu, validate=False)
    heights = {}
    for gear in GEARS:
        p = strut_parameters(gear, scenario)
        standalone = {k: v for k, v in p.items() if k not in ("coupling", "initial.condition")}
        out = strut_probe(strut_fmu, {**standalone, "lift_fraction": 0.0}, ["strut.static_stroke"])
        q = configurations.parameters(md, p)
        m_u, m_l, k_t, g = q["upper.mass"], q["lower.mass"], q["tire.stiffness"], q["gravity"]
        heights[gear] = -(m_u + m_l) * g / k_t - out["strut.static_stroke"]
    x = {g: airframe_vars[f"gear[{i}].x"].start for g, i in GEARS.items()}
    x = {g: float(v) for g, v in x.items()}
    if abs(heights["left"] - heights["right"]) > 1e-12:
        raise ValueError("the main gears differ: no level-roll static trim")
    pitch = (heights["nose"] - heights["left"]) / (x["nose"] - x["left"])
    return {
        "initial.pitch.angle": pitch,
        "initial.roll.angle": 0.0,
        "initial.clearance": min(heights.values()),
    }


# ----------------------------------------------------------------------------------------------
# The SSD


def _connector(parent, name, kind, unit):
    c = ET.SubElement(parent, q("ssd", "Connector"), name=name, kind=kind)
    ET.SubElement(c, q("ssc", "Real"), unit=unit)


def _parameter_binding(component, set_name, values, variables):
    bindings = ET.SubElement(component, q("ssd", "ParameterBindings"))
    binding = ET.SubElement(bindings, q("ssd", "ParameterBinding"))
    pv = ET.SubElement(binding, q("ssd", "ParameterValues"))
    pset = ET.SubElement(pv, q("ssv", "ParameterSet"), version="1.0", name=set_name)
    params = ET.SubElement(pset, q("ssv", "Parameters"))
    for name in sorted(values):
        p = ET.SubElement(params, q("ssv", "Parameter"), name=name)
        v = variables[name]
        if v.type == "Real":
            attrs = {"value": _real(values[name])}
            if v.unit in UNITS:
                attrs["unit"] = v.unit
            ET.SubElement(p, q("ssv", "Real"), attrs)
        else:
            # Enumerations are set through their Integer value (Ecos reads ssv:Integer).
            ET.SubElement(p, q("ssv", "Integer"), value=str(int(values[name])))


def build_ssd(
    name, description, stop_time, airframe_params, struts, airframe_vars, strut_vars, set_name
):
    """SystemStructure.ssd as an ElementTree.

    struts: {instance name: (airframe attachment index, parameters)}.
    """
    root = ET.Element(q("ssd", "SystemStructureDescription"), name=name, version="1.0")
    system = ET.SubElement(root, q("ssd", "System"), name="Helicopter", description=description)
    elements = ET.SubElement(system, q("ssd", "Elements"))

    af = ET.SubElement(
        elements,
        q("ssd", "Component"),
        name=AIRFRAME,
        type=FMU_TYPE,
        source="resources/Airframe.fmu",
    )
    connectors = ET.SubElement(af, q("ssd", "Connectors"))
    for _, (i, _) in sorted(struts.items(), key=lambda kv: kv[1][0]):
        _connector(connectors, f"gear[{i}].force", "input", "N")
    for _, (i, _) in sorted(struts.items(), key=lambda kv: kv[1][0]):
        _connector(connectors, f"gear[{i}].position", "output", "m")
        _connector(connectors, f"gear[{i}].velocity", "output", "m/s")
    _parameter_binding(af, set_name, airframe_params, airframe_vars)

    for instance, (_, params) in sorted(struts.items(), key=lambda kv: kv[1][0]):
        c = ET.SubElement(
            elements,
            q("ssd", "Component"),
            name=instance,
            type=FMU_TYPE,
            source="resources/" + STRUT_FMU,
        )
        cc = ET.SubElement(c, q("ssd", "Connectors"))
        _connector(cc, "attachment.position", "input", "m")
        _connector(cc, "attachment.velocity", "input", "m/s")
        _connector(cc, "strut.force", "output", "N")
        _parameter_binding(c, set_name, params, strut_vars)

    # Motion first, then force: a master that walks the connections in this order gets forces
    # consistent with the attachment motion at each communication point.
    conns = ET.SubElement(system, q("ssd", "Connections"))
    for instance, (i, _) in sorted(struts.items(), key=lambda kv: kv[1][0]):
        for out, inp in [("position", "attachment.position"), ("velocity", "attachment.velocity")]:
            ET.SubElement(
                conns,
                q("ssd", "Connection"),
                startElement=AIRFRAME,
                startConnector=f"gear[{i}].{out}",
                endElement=instance,
                endConnector=inp,
            )
    for instance, (i, _) in sorted(struts.items(), key=lambda kv: kv[1][0]):
        ET.SubElement(
            conns,
            q("ssd", "Connection"),
            startElement=instance,
            startConnector="strut.force",
            endElement=AIRFRAME,
            endConnector=f"gear[{i}].force",
        )

    units = ET.SubElement(root, q("ssd", "Units"))
    for unit, exps in UNITS.items():
        u = ET.SubElement(units, q("ssc", "Unit"), name=unit)
        ET.SubElement(u, q("ssc", "BaseUnit"), {k: str(v) for k, v in exps.items()})
    ET.SubElement(root, q("ssd", "DefaultExperiment"), startTime="0.0", stopTime=_real(stop_time))
    ET.indent(root, space="  ")
    return ET.ElementTree(root)


def write_ssp(path, tree, resources):
    """The .ssp zip: sorted entries, fixed timestamps (reproducible bytes)."""
    buf = io.BytesIO()
    tree.write(buf, encoding="UTF-8", xml_declaration=True)
    entries = {"SystemStructure.ssd": buf.getvalue() + b"\n"}
    for name, path_ in resources.items():
        with open(path_, "rb") as f:
            entries["resources/" + name] = f.read()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".partial"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, entries[name])
    os.replace(tmp, path)


# ----------------------------------------------------------------------------------------------
# Validation


def validate_ssp(path):
    """Problems of an .ssp (empty list: none): XSD validity, then the semantic checks."""
    import fmpy.ssp.ssd as fssd

    problems = []
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        if "SystemStructure.ssd" not in names:
            return ["SystemStructure.ssd missing"]
        doc = etree.fromstring(z.read("SystemStructure.ssd"))
        schema = etree.XMLSchema(
            file=os.path.join(
                os.path.dirname(fssd.__file__), "schema", "SystemStructureDescription.xsd"
            )
        )
        if not schema.validate(doc):
            problems += [f"XSD: line {e.line}: {e.message}" for e in schema.error_log]
        with tempfile.TemporaryDirectory() as tmp:
            fmus = {}
            for n in names:
                if n.startswith("resources/") and n.endswith(".fmu"):
                    z.extract(n, tmp)
                    fmus[n] = model_variables(os.path.join(tmp, n))

    ns = {k: v for k, v in NS.items()}
    components = {}
    for c in doc.iterfind(".//ssd:Component", ns):
        src = c.get("source")
        if src not in fmus:
            problems.append("component {}: source {} not in the package".format(c.get("name"), src))
            continue
        variables = fmus[src]
        connectors = {}
        for k in c.iterfind("ssd:Connectors/ssd:Connector", ns):
            name, kind = k.get("name"), k.get("kind")
            v = variables.get(name)
            if v is None:
                problems.append("{}.{}: no such variable".format(c.get("name"), name))
                continue
            if v.causality != kind:
                problems.append(
                    "{}.{}: connector kind {}, variable causality {}".format(
                        c.get("name"), name, kind, v.causality
                    )
                )
            unit = k.find("ssc:Real", ns)
            if v.type != "Real" or unit is None:
                problems.append("{}.{}: not a Real connector".format(c.get("name"), name))
            elif unit.get("unit") != v.unit:
                problems.append(
                    "{}.{}: unit {}, FMU unit {}".format(
                        c.get("name"), name, unit.get("unit"), v.unit
                    )
                )
            connectors[name] = kind
        for p in c.iterfind(".//ssv:Parameter", ns):
            v = variables.get(p.get("name"))
            if v is None or v.causality != "parameter":
                problems.append("{}: {} is not a parameter".format(c.get("name"), p.get("name")))
                continue
            typed = p[0].tag.split("}")[1]
            want = "Real" if v.type == "Real" else "Integer"
            if typed != want:
                problems.append(
                    "{}: {} is {}, given as {}".format(c.get("name"), v.name, v.type, typed)
                )
        components[c.get("name")] = connectors
    driven = set()
    for k in doc.iterfind(".//ssd:Connection", ns):
        a = (k.get("startElement"), k.get("startConnector"))
        b = (k.get("endElement"), k.get("endConnector"))
        if components.get(a[0], {}).get(a[1]) != "output":
            problems.append("connection from {}.{}: not an output connector".format(*a))
        if components.get(b[0], {}).get(b[1]) != "input":
            problems.append("connection to {}.{}: not an input connector".format(*b))
        if b in driven:
            problems.append("{}.{} is driven twice".format(*b))
        driven.add(b)
    return problems


# ----------------------------------------------------------------------------------------------
# The packages


def scenario_ssp(scenario: Scenario, fmu_dir, out_dir):
    strut_fmu = os.path.join(fmu_dir, STRUT_FMU)
    airframe_fmu = os.path.join(fmu_dir, "Airframe.fmu")
    av, sv = model_variables(airframe_fmu), model_variables(strut_fmu)
    airframe = dict(scenario.airframe)
    if scenario.bump is not None:
        airframe.update(static_trim(strut_fmu, av, scenario))
    struts = {gear: (i, strut_parameters(gear, scenario)) for gear, i in GEARS.items()}
    tree = build_ssd(
        "OleoStrut-" + scenario.name,
        scenario.description,
        scenario.stop_time,
        airframe,
        struts,
        av,
        sv,
        scenario.name,
    )
    path = os.path.join(out_dir, f"{scenario.name}.ssp")
    write_ssp(path, tree, {"Airframe.fmu": airframe_fmu, STRUT_FMU: strut_fmu})
    return path


def coupling_check_ssp(fmu_dir, out_dir, stop_time=0.3):
    """Item 5: one strut (docs/oleostrut.md §9 defaults, attachment mode, touchdown) on an airframe
    of mass M_U with its single loaded attachment point at the centre of gravity, started where
    the standalone 2-DOF landing of §8.2 starts (y_U(0) = -s_air, v = -v_0, lambda = 2/3).
    The other attachment points stay unconnected (zero force)."""
    strut_fmu = os.path.join(fmu_dir, STRUT_FMU)
    airframe_fmu = os.path.join(fmu_dir, "Airframe.fmu")
    av, sv = model_variables(airframe_fmu), model_variables(strut_fmu)
    y_u0 = strut_probe(strut_fmu, {"lift_fraction": 2.0 / 3.0}, ["upper.position"])[
        "upper.position"
    ]
    airframe = {
        "mass": 3500.0,
        "lift_fraction": 2.0 / 3.0,
        "initial.sink_speed": 3.05,
        "initial.clearance": y_u0,
        "gear[1].x": 0.0,
        "gear[1].y": 0.0,
    }
    struts = {"gear": (1, {"coupling": 2, "initial.condition": 1})}
    tree = build_ssd(
        "OleoStrut-coupling-check",
        "One strut on a rigid mass M_U: the 2-DOF landing of docs/oleostrut.md §8.2 as a "
        "co-simulation",
        stop_time,
        airframe,
        struts,
        av,
        sv,
        "coupling-check",
    )
    path = os.path.join(out_dir, "coupling-check.ssp")
    write_ssp(path, tree, {"Airframe.fmu": airframe_fmu, STRUT_FMU: strut_fmu})
    return path


def build_all(fmu_dir, out_dir, names=None):
    paths = []
    for name, s in SCENARIOS.items():
        if names is None or name in names:
            paths.append(scenario_ssp(s, fmu_dir, out_dir))
    if names is None or "coupling-check" in names:
        paths.append(coupling_check_ssp(fmu_dir, out_dir))
    for p in paths:
        problems = validate_ssp(p)
        if problems:
            raise SystemExit("{}:\n  {}".format(p, "\n  ".join(problems)))
    return paths


def main(argv=None) -> int:
    ap = paths.command_parser("ssp", __doc__, fmu=False)
    ap.add_argument("--fmu-dir", default=paths.FMU_DIR)
    ap.add_argument("--out", default=paths.SSP_DIR)
    args = ap.parse_args(argv)
    for p in build_all(args.fmu_dir, args.out):
        print("wrote and validated", os.path.relpath(p))
    return 0
