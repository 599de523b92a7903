"""Airframe cases: the 3-gear system (docs/airframe.md; the SSP packages of ``oleostrut ssp``)
as a second kind of case in the workbench's sweeps, run through the FMPy master of
``oleostrut.cosim.master`` (Gauss-Seidel exchange with input derivatives, 1 ms steps).

A case is a landing scenario of the packages (level, nose-up, rolled), a sink speed, a rotor
lift fraction and a gas temperature (every strut's charge follows docs/oleostrut.md §17.1 from
its servicing values). Each worker process keeps one ``System`` per package and reuses it: the
master ends every run with fmi2Terminate and fmi2Reset, and the case's values are applied after
the package's own parameter bindings. The packages are read from their path (``target/ssp``), so
on a cluster the workers need that folder.
"""

from __future__ import annotations

import hashlib
import json
import os
import threading
from dataclasses import asdict, dataclass

import numpy as np

from .. import configurations, paths
from ..cosim.example import record_list
from ..cosim.master import System
from ..ssp.system import GEARS, strut_parameters
from . import temperature

STEP = 1e-3
STOP = 1.0
SCENARIOS = ("landing-level", "landing-pitched", "landing-rolled")
_SYSTEMS: dict = {}
_LOCK = threading.Lock()


@dataclass(frozen=True)
class AirframeCase:
    scenario: str
    sink_speed: float
    lift: float
    temperature: float
    servicing_temperature: float = 15.0
    ssp_dir: str = paths.SSP_DIR
    stop_time: float = STOP
    kind: str = "airframe"

    @property
    def id(self) -> str:
        text = json.dumps(asdict(self), sort_keys=True)
        return "airframe-" + hashlib.sha256(text.encode()).hexdigest()[:16]


def system(path: str) -> System:
    with _LOCK:
        s = _SYSTEMS.get(path)
        if s is None:
            s = _SYSTEMS[path] = System(path)
            for c in s.components.values():
                c.base_parameters = list(c.parameters)
        return s


def strut_charge(gear: str, case: AirframeCase) -> dict:
    """The gear's charge pressures at the case's temperature."""
    p = {**configurations.DOUBLE_STAGE, **strut_parameters(gear)}
    charge = {k: p[k] for k in temperature.PRESSURES}
    return temperature.charge_at(charge, case.temperature, case.servicing_temperature)


def evaluate(runner, case: AirframeCase) -> dict:
    """Peak loads of one airframe landing (``runner``, the worker's DropRunner, is not used)."""
    if case.scenario not in SCENARIOS:
        raise ValueError(f"unknown airframe scenario {case.scenario!r}")
    s = system(os.path.join(case.ssp_dir, case.scenario + ".ssp"))
    for name, c in s.components.items():
        c.parameters = list(c.base_parameters)
        if name == "airframe":
            c.parameters += [("lift_fraction", case.lift), ("initial.sink_speed", case.sink_speed)]
        else:
            c.parameters += list(strut_charge(name, case).items())
    r = s.run(case.stop_time, STEP, derivatives=True, record=record_list())
    row = {
        "scenario": case.scenario,
        "sink_speed": case.sink_speed,
        "lift": case.lift,
        "temperature": case.temperature,
        "load_factor_peak": float(np.max(r["airframe.load_factor"])),
        "pitch_min": float(np.min(r["airframe.pitch.angle"])),
        "pitch_max": float(np.max(r["airframe.pitch.angle"])),
        "roll_min": float(np.min(r["airframe.roll.angle"])),
        "roll_max": float(np.max(r["airframe.roll.angle"])),
    }
    for gear in GEARS:
        s_max = float(s.components[gear].vars["strut.stroke_max"].start)
        row[f"{gear}.strut_force_peak"] = float(np.max(r[f"{gear}.strut.force"]))
        row[f"{gear}.tire_force_peak"] = float(np.max(r[f"{gear}.tire.force"]))
        row[f"{gear}.stroke_peak"] = float(np.max(r[f"{gear}.strut.stroke"]))
        row[f"{gear}.stroke_margin"] = s_max - row[f"{gear}.stroke_peak"]
    return row
