"""Runs OleoStrut.fmu through FMPy: an explicit fmi2DoStep loop on fmpy.fmi2.FMU2Slave.

The loop sets ``road.height`` and ``road.rate`` from the analytic road at every communication
point, and passes their time derivatives (rate and acceleration) with fmi2SetRealInputDerivatives,
so the FMU extrapolates the road quadratically over each step (its canInterpolateInputs). The
road's breakpoints (bump start and end, end of the sine ramp) are communication points, so no
step straddles a jump of the road acceleration. FMPy's ``simulate_fmu`` with an ``input=`` table
would hold or interpolate a sampled table instead.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import tempfile
import time as _time
from dataclasses import dataclass, field

import numpy as np

import fmpy
from fmpy.fmi2 import (FMU2Slave, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       fmi2Integer, fmi2Real, fmi2ValueReference)

from . import config

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_FMU = os.path.join(ROOT, "target", "fmu", "OleoStrut.fmu")

_KEEP_ALIVE = []  # ctypes callbacks must outlive the instances that hold raw pointers to them


class FmuError(RuntimeError):
    """An FMI call failed; the message carries the FMU's log."""


class Model:
    """An OleoStrut FMU extracted once, with its model description.

    ``unzipdir`` given: use that extracted folder (e.g. in a worker process), else extract ``path``
    into a private temporary folder, so a rebuild of the FMU file during a run cannot interfere.
    """

    def __init__(self, path: str = DEFAULT_FMU, unzipdir: str | None = None):
        self.path = os.path.abspath(path)
        self._owned = None
        if unzipdir is None:
            if not os.path.isfile(self.path):
                raise FileNotFoundError(f"{self.path} not found; build it with: bash scripts/build-fmu.sh")
            self._owned = tempfile.mkdtemp(prefix="oleostrut_studies_")
            unzipdir = fmpy.extract(self.path, unzipdir=self._owned)
        self.unzipdir = unzipdir
        self.md = fmpy.read_model_description(unzipdir)
        self.variables = {v.name: v for v in self.md.modelVariables}

    def close(self):
        if self._owned:
            shutil.rmtree(self._owned, ignore_errors=True)
            self._owned = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- parameters --------------------------------------------------------------------------

    def check_start_values(self, start_values: dict) -> dict:
        """Typed start values; ValueError for names that are not settable parameters."""
        typed = {}
        for name, value in start_values.items():
            v = self.variables.get(name)
            if v is None:
                close = [n for n in self.variables if name.split(".")[-1] in n]
                hint = f" (did you mean {', '.join(close[:4])}?)" if close else ""
                raise ValueError(f"unknown variable {name!r}{hint}")
            if v.causality != "parameter":
                raise ValueError(f"{name!r} is a {v.causality}, not a parameter")
            if v.type == "Real":
                typed[name] = float(value)
            elif v.type in ("Integer", "Enumeration"):
                if float(value) != int(float(value)):
                    raise ValueError(f"{name!r} is an {v.type}: got {value!r}")
                typed[name] = int(float(value))
            else:
                raise ValueError(f"{name!r} has type {v.type}, which the studies do not set")
        return typed

    def parameters(self, start_values: dict | None = None) -> dict:
        """Numeric parameter values of a run: model-description starts overridden by start_values."""
        values = {}
        for v in self.md.modelVariables:
            if v.causality == "parameter" and v.start is not None and v.type != "Boolean":
                try:
                    values[v.name] = float(v.start)
                except ValueError:
                    pass
        values.update({k: float(x) for k, x in (start_values or {}).items()})
        return values

    @property
    def default_experiment(self):
        e = self.md.defaultExperiment
        return dict(start=float(e.startTime), stop=float(e.stopTime), step=float(e.stepSize),
                    tolerance=float(e.tolerance))


def _collecting_callbacks(messages: list):
    def log(env, instance, status, category, message):
        messages.append((int(status), (category or b"").decode(errors="replace"),
                         (message or b"").decode(errors="replace")))

    cb = fmi2CallbackFunctions()
    logger = fmi2CallbackLoggerTYPE(log)
    _KEEP_ALIVE.append(logger)
    cb.logger = logger
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(ctypes.byref(cb))
    return cb


@dataclass
class RunResult:
    """The samples of one run (structured array: ``time`` and one column per output), the
    parameters it ran with, the FMU's calculated parameters and the run's cost."""

    data: np.ndarray
    params: dict
    calculated: dict
    elapsed: float
    steps: int
    warnings: list = field(default_factory=list)


def simulate(model: Model, case, tolerance: float = config.TOLERANCE) -> RunResult:
    """Run one case (scenarios.Case) and return every communication point's outputs."""
    start_values = model.check_start_values(case.start_values)
    v = model.variables
    real_out = [n for n in case.outputs if v[n].type == "Real"]
    bool_out = [n for n in case.outputs if v[n].type == "Boolean"]
    calc_names = [n for n, x in v.items() if x.causality == "calculatedParameter" and x.type == "Real"]

    grid = case.grid()
    z, zd, zdd = case.road.profile(grid)

    messages: list = []
    slave = FMU2Slave(guid=model.md.guid, unzipDirectory=model.unzipdir,
                      modelIdentifier=model.md.coSimulation.modelIdentifier,
                      instanceName=f"{case.study}-{case.config}")
    t_wall = _time.perf_counter()
    slave.instantiate(callbacks=_collecting_callbacks(messages), loggingOn=False)
    try:
        try:
            slave.setupExperiment(tolerance=tolerance, startTime=float(grid[0]),
                                  stopTime=float(grid[-1]))
            slave.enterInitializationMode()
            for name, value in start_values.items():
                if isinstance(value, int):
                    slave.setInteger([v[name].valueReference], [value])
                else:
                    slave.setReal([v[name].valueReference], [value])
            road_vr = [v["road.height"].valueReference, v["road.rate"].valueReference]
            slave.setReal(road_vr, [float(z[0]), float(zd[0])])
            slave.exitInitializationMode()
            calculated = dict(zip(calc_names, slave.getReal([v[n].valueReference for n in calc_names])))

            # Raw calls with preallocated ctypes arrays: the per-step overhead is what limits the
            # long sine runs.
            comp = slave.component
            n_r, n_b = len(real_out), len(bool_out)
            in_vr = (fmi2ValueReference * 2)(*road_vr)
            in_val = (fmi2Real * 2)()
            in_der = (fmi2Real * 2)()
            in_ord = (fmi2Integer * 2)(1, 1)
            r_vr = (fmi2ValueReference * n_r)(*[v[n].valueReference for n in real_out])
            r_val = (fmi2Real * n_r)()
            b_vr = (fmi2ValueReference * max(n_b, 1))(*[v[n].valueReference for n in bool_out])
            b_val = (fmi2Boolean * max(n_b, 1))()
            r_np = np.frombuffer(r_val, dtype=np.float64)  # views on the ctypes buffers
            b_np = np.frombuffer(b_val, dtype=np.int32)[:n_b]
            reals = np.empty((grid.size, n_r))
            bools = np.empty((grid.size, n_b), dtype=bool)

            set_real, set_der = slave.fmi2SetReal, slave.fmi2SetRealInputDerivatives
            do_step, get_real, get_bool = slave.fmi2DoStep, slave.fmi2GetReal, slave.fmi2GetBoolean

            def sample(k):
                get_real(comp, r_vr, n_r, r_val)
                reals[k] = r_np
                if n_b:
                    get_bool(comp, b_vr, n_b, b_val)
                    bools[k] = b_np

            actions = {}
            for t_a, name, value in case.actions:
                k_a = int(np.argmin(np.abs(grid - t_a)))
                actions.setdefault(k_a, []).append((v[name].valueReference, float(value)))
            for vr_a, value in actions.pop(0, []):
                slave.setReal([vr_a], [value])
            sample(0)
            zl, zdl, zddl, tl = z.tolist(), zd.tolist(), zdd.tolist(), grid.tolist()
            for k in range(grid.size - 1):
                if k in actions:
                    for vr_a, value in actions[k]:
                        slave.setReal([vr_a], [value])
                in_val[0], in_val[1] = zl[k], zdl[k]
                in_der[0], in_der[1] = zdl[k], zddl[k]
                set_real(comp, in_vr, 2, in_val)
                set_der(comp, in_vr, 2, in_ord, in_der)
                do_step(comp, tl[k], tl[k + 1] - tl[k], 1)
                sample(k + 1)
            slave.terminate()
        except Exception as e:  # FMICallException and friends: attach the FMU's log
            log = "; ".join(m for _, _, m in messages[-5:])
            raise FmuError(f"{case.name}: {e}" + (f" -- FMU log: {log}" if log else "")) from e
    finally:
        slave.freeInstance()
    elapsed = _time.perf_counter() - t_wall

    dtype = [("time", float)] + [(n, float) for n in real_out] + [(n, bool) for n in bool_out]
    data = np.empty(grid.size, dtype=dtype)
    data["time"] = grid
    for i, n in enumerate(real_out):
        data[n] = reals[:, i]
    for i, n in enumerate(bool_out):
        data[n] = bools[:, i]
    warnings = [m for status, _, m in messages if status == 1]
    return RunResult(data=data, params=model.parameters(start_values), calculated=calculated,
                     elapsed=elapsed, steps=grid.size - 1, warnings=warnings)

