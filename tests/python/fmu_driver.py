"""Drives OleoStrut through fmpy.fmi2.FMU2Slave step by step; used by the tests and by the
fresh-process child of test_fmu_state.py (restore_child.py)."""

from __future__ import annotations

from ctypes import byref

import fmpy
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

TOLERANCE = 1e-6
STEP = 1e-3
_KEEP_ALIVE = []


def callbacks_collecting(messages: list):
    """fmi2CallbackFunctions whose logger appends (status, category, message) to messages."""

    def log(env, instance, status, category, message):
        messages.append((status, (category or b"").decode(), (message or b"").decode()))

    cb = fmi2CallbackFunctions()
    logger = fmi2CallbackLoggerTYPE(log)
    _KEEP_ALIVE.append(logger)  # the C side keeps a raw pointer to it
    cb.logger = logger
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
    # FMPy's native proxy formats the variadic message before it reaches Python.
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(cb))
    return cb


def open_slave(unzipdir, model_description, name="oleostrut", messages=None, start_values=None,
               initialize=True, tolerance=TOLERANCE):
    """Instantiate (and by default initialize at t = 0) a Co-Simulation instance."""
    slave = FMU2Slave(guid=model_description.guid, unzipDirectory=unzipdir,
                      modelIdentifier=model_description.coSimulation.modelIdentifier, instanceName=name)
    cb = callbacks_collecting(messages) if messages is not None else None
    slave.instantiate(callbacks=cb, loggingOn=messages is not None)
    if initialize:
        vrs = {v.name: v for v in model_description.modelVariables}
        slave.setupExperiment(tolerance=tolerance, startTime=0.0)
        slave.enterInitializationMode()
        for key, value in (start_values or {}).items():
            v = vrs[key]
            if v.type == "Real":
                slave.setReal([v.valueReference], [float(value)])
            else:
                slave.setInteger([v.valueReference], [int(value)])
        slave.exitInitializationMode()
    return slave


def step_times(k0, k1, h=STEP):
    """Communication points k h for k0 <= k < k1: the same floats in every process."""
    return [k * h for k in range(k0, k1)]


def run_steps(slave, k0, k1, vrs, h=STEP):
    """doStep from k0 h to k1 h; returns the values of vrs after each step (one list per step)."""
    out = []
    for t in step_times(k0, k1, h):
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        if vrs:
            out.append(slave.getReal(vrs))
    return out
