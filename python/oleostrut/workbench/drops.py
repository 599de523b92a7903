"""One drop on a reused FMU instance, and the figures of 14 CFR / CS 29.725 and 29.727 built from
drops (docs/oleostrut.md §17).

``DropRunner`` keeps one instantiated FMU2Slave and starts every run with fmi2Reset, so a worker
unzips and loads the FMU once. A drop is the landing of docs/oleostrut.md §8.2 with other start
values: it runs at the same 1 ms communication steps as the studies, with the same outputs, and
stops at the first sample after the peak stroke. The figures of the first compression
(``metrics.landing_metrics``) are therefore those of the full 1.5 s run at 1 ms: the samples up to
t_pk are the same samples.

29.725 (limit drop). The drop height h (at least 8 in) gives the sink speed v_0 = sqrt(2 g h); the
rotor lift L = lambda W (lambda at most 2/3, 29.473(a)). Two ways to put the lift into a drop:

* *lift applied directly* (what the FMU does with ``lift_fraction``): the full mass W lands at v_0
  with the lift acting throughout; the limit inertia load factor is then
  n_direct = (F_s + L) / W = F_pk / (W g) + lambda, the upward non-gravity force over the weight;
* *effective mass* (29.725(d), (e)): the rig drops the mass W_e = W (h + (1 - lambda) d) / (h + d)
  freely from h, with d the drop mass's travel after contact (tyre deflection plus the axle's
  travel relative to it, here y_U(0) - min y_U over the first compression); the drop-test load
  factor is n_j = a_pk / g + 1 of the drop mass and the limit inertia load factor
  n_725 = n_j W_e / W + lambda. W_e depends on d, which depends on the drop: the fixed point is
  found by secant iteration on d until the drop's travel equals the d of its W_e within 1e-6 m
  (three to four drops).

Both drops bring the same energy into the gear, W g (h + (1 - lambda) d): they differ in the mass
that carries it (W_e < W decelerates faster for the same force), so n_725 and n_direct are not the
same number; the table gives both and their ratio.

29.727 (reserve energy): drop height 1.5 h, lift at most 1.5 times the limit lift (so at most
lambda = 1 for lambda = 2/3), applied directly. The gear must not collapse; here that means no
bottoming: the stroke margin s_max - s_pk must stay above the case file's minimum.
"""

from __future__ import annotations

import math
import shutil
import tempfile

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave, fmi2Boolean, fmi2Real, fmi2ValueReference

from .. import configurations, metrics
from ..fmu import callbacks

STEP = 1e-3
STOP = 1.5
TOLERANCE = configurations.TOLERANCE
#: What a drop records: what ``metrics.landing_metrics`` reads.
REALS = (
    "strut.stroke",
    "strut.stroke_rate",
    "strut.force",
    "tire.force",
    "upper.acceleration",
    "upper.position",
    "energy.balance_error",
)
BOOLS = ("gas.secondary_active",)
#: The travel d of 29.725(d) converges when it changes by less than this between two drops.
TRAVEL_TOL = 1e-6
MAX_ITER = 8


class DropRunner:
    """One FMU instance, reused with fmi2Reset for every run."""

    def __init__(self, fmu_path: str):
        self._dir = tempfile.mkdtemp(prefix="oleostrut-wb-")
        unzipdir = fmpy.extract(fmu_path, unzipdir=self._dir)
        self.md = fmpy.read_model_description(unzipdir)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.defaults = configurations.parameters(self.md)
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="workbench",
        )
        # The FMU's warnings (a drop that bottoms) are collected, not printed: the rows say it.
        self.messages: list = []
        self.slave.instantiate(callbacks=callbacks(self.messages), loggingOn=False)
        self._fresh = True
        self.runs = 0
        v = self.variables
        n_r, n_b = len(REALS), len(BOOLS)
        self._r_vr = (fmi2ValueReference * n_r)(*[v[n].valueReference for n in REALS])
        self._r_val = (fmi2Real * n_r)()
        self._b_vr = (fmi2ValueReference * n_b)(*[v[n].valueReference for n in BOOLS])
        self._b_val = (fmi2Boolean * n_b)()
        self._calc = [n for n, x in v.items() if x.causality == "calculatedParameter"]

    def close(self):
        try:
            self.slave.freeInstance()
        finally:
            shutil.rmtree(self._dir, ignore_errors=True)

    def start(self, start_values: dict, stop: float = STOP) -> dict:
        """Reset the instance, set the start values, initialize; returns the calculated
        parameters."""
        s, v = self.slave, self.variables
        if not self._fresh:
            s.reset()
        self._fresh = False
        self.messages.clear()
        self.runs += 1
        s.setupExperiment(tolerance=TOLERANCE, startTime=0.0, stopTime=stop)
        s.enterInitializationMode()
        for name, value in start_values.items():
            var = v[name]
            if var.type == "Real":
                s.setReal([var.valueReference], [float(value)])
            else:
                s.setInteger([var.valueReference], [int(value)])
        s.exitInitializationMode()
        vrs = [v[n].valueReference for n in self._calc]
        return dict(zip(self._calc, s.getReal(vrs), strict=True))

    def drop(self, start_values: dict, stop: float = STOP) -> tuple[np.ndarray, dict]:
        """A landing at 1 ms steps up to the first sample after the peak stroke (or ``stop``):
        the samples as a structured array (``time`` and REALS, BOOLS) and the run's parameters."""
        self.start(start_values, stop)
        s = self.slave
        comp, n_r, n_b = s.component, len(REALS), len(BOOLS)
        get_real, get_bool, do_step = s.fmi2GetReal, s.fmi2GetBoolean, s.fmi2DoStep
        r_vr, r_val, b_vr, b_val = self._r_vr, self._r_val, self._b_vr, self._b_val
        rows, brows = [], []
        k_max = int(round(stop / STEP))
        k = 0
        while True:
            get_real(comp, r_vr, n_r, r_val)
            get_bool(comp, b_vr, n_b, b_val)
            rows.append(tuple(r_val))
            brows.append(b_val[0])
            # The first compression ends at the sample of the largest stroke: stop one after it.
            if k >= 2 and rows[-1][0] < rows[-2][0] or k >= k_max:
                break
            do_step(comp, k * STEP, STEP, 1)
            k += 1
        reals = np.asarray(rows)
        dtype = [("time", float)] + [(n, float) for n in REALS] + [(n, bool) for n in BOOLS]
        data = np.empty(len(rows), dtype=dtype)
        data["time"] = np.arange(len(rows)) * STEP
        for i, n in enumerate(REALS):
            data[n] = reals[:, i]
        data[BOOLS[0]] = np.asarray(brows, dtype=bool)
        params = dict(self.defaults)
        params.update({k: float(x) for k, x in start_values.items()})
        return data, params


def sink_speed(height: float, g: float = 9.80665) -> float:
    """Free-fall speed after a drop of ``height``."""
    return math.sqrt(2.0 * g * height)


def landing_values(charge: dict, weight: float, speed: float, lift: float) -> dict:
    """Start values of a standalone landing (docs/oleostrut.md §8.2) of this charge."""
    return {
        **charge,
        "upper.mass": float(weight),
        "initial.sink_speed": float(speed),
        "lift_fraction": float(lift),
        "coupling": configurations.STANDALONE,
        "initial.condition": configurations.TOUCHDOWN,
    }


def first_compression(runner: DropRunner, values: dict) -> dict:
    """The §8.2 figures of one drop, plus the drop mass's travel d and the stroke margin."""
    data, params = runner.drop(values)
    m = metrics.landing_metrics(data, params)
    k = metrics.first_compression(data)
    m["travel"] = float(data["upper.position"][0] - data["upper.position"][: k + 1].min())
    m["stroke_margin"] = params["strut.stroke_max"] - m["stroke_peak"]
    m["sampled"] = len(data)
    return m


def limit_drop(runner: DropRunner, charge: dict, weight: float, height: float, lift: float):
    """29.725: the lift-direct drop and the effective-mass drop (fixed point of W_e(d))."""
    g = runner.defaults["gravity"]
    v0 = sink_speed(height, g)
    direct = first_compression(runner, landing_values(charge, weight, v0, lift))
    # Secant iteration on g(d) = travel(W_e(d)) - d, from the lift-direct drop's travel.
    d, g_prev, d_prev = direct["travel"], None, None
    for iteration in range(1, MAX_ITER + 1):
        w_e = weight * (height + (1.0 - lift) * d) / (height + d)
        eff = first_compression(runner, landing_values(charge, w_e, v0, 0.0))
        iterations, d_used = iteration, d
        g_d = eff["travel"] - d
        if abs(g_d) < TRAVEL_TOL:
            break
        if g_prev is None or g_d == g_prev:
            d_next = eff["travel"]
        else:
            d_next = d - g_d * (d - d_prev) / (g_d - g_prev)
        d_prev, g_prev, d = d, g_d, d_next
    n_j = eff["accel_peak"] / g + 1.0
    return {
        "sink_speed": v0,
        "direct": direct,
        "effective": eff,
        "effective_mass": w_e,
        "travel": d_used,  # the d of W_e; the drop's own travel is within TRAVEL_TOL of it
        "iterations": iterations,
        "n_j": n_j,
        "n_725": n_j * w_e / weight + lift,
        "n_direct": direct["accel_peak"] / g + 1.0,
    }


def reserve_drop(runner, charge, weight, height, lift, height_factor=1.5, lift_factor=1.5):
    """29.727: 1.5 h, lift 1.5 L (at most the weight), applied directly."""
    g = runner.defaults["gravity"]
    h_r, lam_r = height_factor * height, min(lift_factor * lift, 1.0)
    m = first_compression(runner, landing_values(charge, weight, sink_speed(h_r, g), lam_r))
    m.update(height=h_r, lift=lam_r, n=m["accel_peak"] / g + 1.0)
    return m


def bump_delta_n(runner: DropRunner, charge: dict, weight: float, road, stop: float = 1.2):
    """Peak load-factor increment max (F_s - W g)/(W g) of a bump taxi from static equilibrium
    without lift (docs/oleostrut.md §8.3), on the studies' grid (1 ms plus the bump's start and
    end), driven as ``fmu.simulate`` drives it. ``stop`` cuts the run short of the studies' 3 s:
    the peak comes while the wheel is on the bump or just after it."""
    from ..fmu import fmi2Integer
    from ..studies.scenarios import Case

    values = {
        **charge,
        "upper.mass": float(weight),
        "lift_fraction": 0.0,
        "coupling": configurations.STANDALONE,
        "initial.condition": configurations.STATIC,
    }
    grid = Case("bump", "custom", "opt", values, road, stop, STEP, ()).grid()
    z, zd, zdd = road.profile(grid)
    runner.start(values, stop)
    s, v = runner.slave, runner.variables
    comp = s.component
    in_vr = (fmi2ValueReference * 2)(v["road.height"].valueReference, v["road.rate"].valueReference)
    in_val, in_der, in_ord = (fmi2Real * 2)(), (fmi2Real * 2)(), (fmi2Integer * 2)(1, 1)
    f_vr = (fmi2ValueReference * 1)(v["strut.force"].valueReference)
    f_val = (fmi2Real * 1)()
    set_real, set_der = s.fmi2SetReal, s.fmi2SetRealInputDerivatives
    do_step, get_real = s.fmi2DoStep, s.fmi2GetReal
    get_real(comp, f_vr, 1, f_val)
    f_max = f_val[0]
    zl, zdl, zddl, tl = z.tolist(), zd.tolist(), zdd.tolist(), grid.tolist()
    for k in range(len(tl) - 1):
        in_val[0], in_val[1] = zl[k], zdl[k]
        in_der[0], in_der[1] = zdl[k], zddl[k]
        set_real(comp, in_vr, 2, in_val)
        set_der(comp, in_vr, 2, in_ord, in_der)
        do_step(comp, tl[k], tl[k + 1] - tl[k], 1)
        get_real(comp, f_vr, 1, f_val)
        f_max = max(f_max, f_val[0])
    w = weight * runner.defaults["gravity"]
    return (f_max - w) / w
