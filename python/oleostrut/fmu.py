"""The one FMPy driver of OleoStrut.fmu (and of the other FMUs of the repository): callbacks with
FMPy's logger proxy, FMU2Slave set-up, and the studies' explicit fmi2DoStep loop.

* ``callbacks(messages)``: fmi2CallbackFunctions whose logger appends (status, category, message)
  to a list. FMPy's native proxy formats the variadic C message before it reaches Python; without
  it the Python logger only ever sees the format string (e.g. the literal "g: %s").
* ``instantiate`` / ``open_slave``: an FMU2Slave, instantiated (and initialized with start values).
* ``Model`` and ``simulate``: an FMU extracted once, and one run of a case: at every communication
  point the loop sets ``road.height`` and ``road.rate`` from the analytic road and passes their
  time derivatives (rate and acceleration) with fmi2SetRealInputDerivatives, so the FMU extrapolates
  the road quadratically over each step (its canInterpolateInputs). The road's breakpoints are
  communication points, so no step straddles a jump of the road acceleration. FMPy's
  ``simulate_fmu`` with an ``input=`` table would hold or interpolate a sampled table instead.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import tempfile
import time as _time
from dataclasses import dataclass, field

import fmpy
import numpy as np
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    fmi2ValueReference,
)
from fmpy.logging import addLoggerProxy

from . import configurations, paths

TOLERANCE = configurations.TOLERANCE
STEP = 1e-3
_KEEP_ALIVE = []  # ctypes callbacks must outlive the instances that hold raw pointers to them


class FmuError(RuntimeError):
    """An FMI call failed; the message carries the FMU's log."""


def callbacks(messages: list, echo_errors: bool = False) -> fmi2CallbackFunctions:
    """fmi2CallbackFunctions whose logger appends (status, category, message) to ``messages``;
    with ``echo_errors`` an fmi2Error or fmi2Fatal message is printed as well."""

    def log(env, instance, status, category, message):
        text = (message or b"").decode(errors="replace")
        messages.append((int(status), (category or b"").decode(errors="replace"), text))
        if echo_errors and status >= 3:
            print(f"[FMU error] {(instance or b'').decode(errors='replace')}: {text}")

    cb = fmi2CallbackFunctions()
    logger = fmi2CallbackLoggerTYPE(log)
    _KEEP_ALIVE.append(logger)
    cb.logger = logger
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
    addLoggerProxy(ctypes.byref(cb))
    return cb


def slave(unzipdir: str, model_description, name: str = "oleostrut") -> FMU2Slave:
    """An FMU2Slave of an extracted FMU (not instantiated yet)."""
    return FMU2Slave(
        guid=model_description.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=model_description.coSimulation.modelIdentifier,
        instanceName=name,
    )


def set_value(s: FMU2Slave, variable, value) -> None:
    """Set one variable by its model-description entry, with the FMI type it is declared with."""
    if variable.type == "Real":
        s.setReal([variable.valueReference], [float(value)])
    elif variable.type in ("Integer", "Enumeration"):
        s.setInteger([variable.valueReference], [int(float(value))])
    elif variable.type == "Boolean":
        s.setBoolean([variable.valueReference], [str(value).lower() in ("true", "1", "1.0")])
    else:
        raise ValueError(f"{variable.name}: type {variable.type} cannot be set")


def get_value(s: FMU2Slave, variable) -> float:
    """One variable's value as a float (Boolean and Integer too)."""
    if variable.type == "Real":
        return s.getReal([variable.valueReference])[0]
    if variable.type == "Boolean":
        return float(s.getBoolean([variable.valueReference])[0])
    return float(s.getInteger([variable.valueReference])[0])


def open_slave(
    unzipdir,
    model_description,
    name="oleostrut",
    messages=None,
    start_values=None,
    initialize=True,
    tolerance=TOLERANCE,
    inputs=None,
):
    """Instantiate (and by default initialize at t = 0 with these start values and inputs) a
    Co-Simulation instance; ``messages``: a list that collects the FMU's log (logging on)."""
    s = slave(unzipdir, model_description, name)
    cb = callbacks(messages) if messages is not None else None
    s.instantiate(callbacks=cb, loggingOn=messages is not None)
    if initialize:
        variables = {v.name: v for v in model_description.modelVariables}
        s.setupExperiment(tolerance=tolerance, startTime=0.0)
        s.enterInitializationMode()
        for key, value in {**(start_values or {}), **(inputs or {})}.items():
            set_value(s, variables[key], value)
        s.exitInitializationMode()
    return s


def step_times(k0, k1, h=STEP):
    """Communication points k h for k0 <= k < k1: the same floats in every process."""
    return [k * h for k in range(k0, k1)]


def run_steps(s, k0, k1, vrs, h=STEP):
    """doStep from k0 h to k1 h; returns the values of vrs after each step (one list per step)."""
    out = []
    for t in step_times(k0, k1, h):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        if vrs:
            out.append(s.getReal(vrs))
    return out


class Model:
    """An FMU extracted once, with its model description.

    ``unzipdir`` given: use that extracted folder (e.g. in a worker process), else extract ``path``
    into a private temporary folder, so a rebuild of the FMU file during a run cannot interfere.
    """

    def __init__(self, path: str = paths.DEFAULT_FMU, unzipdir: str | None = None):
        self.path = str(path)
        self._owned = None
        if unzipdir is None:
            self.path = os.path.abspath(self.path)
            if not os.path.isfile(self.path):
                raise FileNotFoundError(
                    f"{self.path} not found; build it with: bash scripts/build-fmu.sh"
                )
            self._owned = tempfile.mkdtemp(prefix="oleostrut_")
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
        """Numeric parameter values of a run (configurations.parameters)."""
        return configurations.parameters(self.md, start_values)

    @property
    def default_experiment(self):
        e = self.md.defaultExperiment
        return dict(
            start=float(e.startTime),
            stop=float(e.stopTime),
            step=float(e.stepSize),
            tolerance=float(e.tolerance),
        )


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


def simulate(model: Model, case, tolerance: float = TOLERANCE) -> RunResult:
    """Run one case (studies.scenarios.Case) and return every communication point's outputs."""
    start_values = model.check_start_values(case.start_values)
    v = model.variables
    real_out = [n for n in case.outputs if v[n].type == "Real"]
    bool_out = [n for n in case.outputs if v[n].type == "Boolean"]
    calc_names = [
        n for n, x in v.items() if x.causality == "calculatedParameter" and x.type == "Real"
    ]

    grid = case.grid()
    z, zd, zdd = case.road.profile(grid)

    messages: list = []
    s = slave(model.unzipdir, model.md, f"{case.study}-{case.config}")
    t_wall = _time.perf_counter()
    s.instantiate(callbacks=callbacks(messages), loggingOn=False)
    try:
        try:
            s.setupExperiment(
                tolerance=tolerance, startTime=float(grid[0]), stopTime=float(grid[-1])
            )
            s.enterInitializationMode()
            for name, value in start_values.items():
                set_value(s, v[name], value)
            road_vr = [v["road.height"].valueReference, v["road.rate"].valueReference]
            s.setReal(road_vr, [float(z[0]), float(zd[0])])
            s.exitInitializationMode()
            calculated = dict(
                zip(calc_names, s.getReal([v[n].valueReference for n in calc_names]), strict=True)
            )

            # Raw calls with preallocated ctypes arrays: the per-step overhead is what limits the
            # long sine runs.
            comp = s.component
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

            set_real, set_der = s.fmi2SetReal, s.fmi2SetRealInputDerivatives
            do_step, get_real, get_bool = s.fmi2DoStep, s.fmi2GetReal, s.fmi2GetBoolean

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
                s.setReal([vr_a], [value])
            sample(0)
            zl, zdl, zddl, tl = z.tolist(), zd.tolist(), zdd.tolist(), grid.tolist()
            for k in range(grid.size - 1):
                for vr_a, value in actions.get(k, ()):
                    s.setReal([vr_a], [value])
                in_val[0], in_val[1] = zl[k], zdl[k]
                in_der[0], in_der[1] = zdl[k], zddl[k]
                set_real(comp, in_vr, 2, in_val)
                set_der(comp, in_vr, 2, in_ord, in_der)
                do_step(comp, tl[k], tl[k + 1] - tl[k], 1)
                sample(k + 1)
            s.terminate()
        except Exception as e:  # FMICallException and friends: attach the FMU's log
            log = "; ".join(m for _, _, m in messages[-5:])
            raise FmuError(f"{case.name}: {e}" + (f" -- FMU log: {log}" if log else "")) from e
    finally:
        s.freeInstance()
    elapsed = _time.perf_counter() - t_wall

    dtype = [("time", float)] + [(n, float) for n in real_out] + [(n, bool) for n in bool_out]
    data = np.empty(grid.size, dtype=dtype)
    data["time"] = grid
    for i, n in enumerate(real_out):
        data[n] = reals[:, i]
    for i, n in enumerate(bool_out):
        data[n] = bools[:, i]
    warnings = [m for status, _, m in messages if status == 1]
    return RunResult(
        data=data,
        params=model.parameters(start_values),
        calculated=calculated,
        elapsed=elapsed,
        steps=grid.size - 1,
        warnings=warnings,
    )
