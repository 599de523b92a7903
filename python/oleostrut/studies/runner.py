"""Runs the cases in parallel worker processes and reduces each run to its metrics.

Each worker extracts nothing: it opens the FMU folder the parent extracted once. A worker returns
the case's metrics and the samples the report needs (everything for landings, bumps and checks;
for the sine only the evaluation and settling windows, thinned).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
import time
import traceback
from dataclasses import dataclass, field

import numpy as np

from .. import fmu, metrics
from ..configurations import TOLERANCE

_MODEL = None  # the worker's fmu.Model


@dataclass
class Outcome:
    case: object  # scenarios.Case
    metrics: dict = field(default_factory=dict)
    data: np.ndarray | None = None
    params: dict = field(default_factory=dict)
    calculated: dict = field(default_factory=dict)
    elapsed: float = 0.0
    steps: int = 0
    warnings: list = field(default_factory=list)
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


def reduce(case, result: fmu.RunResult) -> Outcome:
    """Metrics of one run, and the samples kept for plots and time-series files."""
    d, p = result.data, result.params
    data = d
    if case.study == "landing":
        m = metrics.landing_metrics(d, p)
    elif case.study == "bump":
        m = metrics.bump_metrics(d, p, case.road.t0)
        m.update(surface=case.meta["surface"], height=case.meta["height"])
    elif case.study == "sine":
        mt = case.meta
        m = metrics.transmissibility(
            d, mt["amplitude"], mt["frequency"], mt["settling_periods"], mt["window_periods"]
        )
        (_, b), (a, _) = metrics.sine_windows(
            mt["frequency"], mt["settling_periods"], mt["window_periods"]
        )
        keep = (d["time"] >= a - 1e-9) & (d["time"] <= b + 1e-9)
        data = d[keep][::4]
    elif case.study == "checks" and case.meta["kind"] == "static":
        m = {
            "stroke_start": float(d["strut.stroke"][0]),
            "stroke_end": float(d["strut.stroke"][-1]),
            "stroke_drift": float(np.ptp(d["strut.stroke"])),
            "gas_force": float(d["strut.gas_force"][-1]),
            "upper_position": float(d["upper.position"][-1]),
            "lower_position": float(d["lower.position"][-1]),
            "tire_force": float(d["tire.force"][-1]),
        }
    elif case.study == "checks" and case.meta["kind"] == "oscillation":
        osc = metrics.oscillation_frequency(d["time"], d["upper.position"])
        m = {
            "heave_frequency": osc["frequency"],
            "periods": osc["periods"],
            "period_spread": osc["period_spread"],
            "damping_ratio": osc["damping_ratio"],
            "static_stiffness": metrics.secant_stiffness(d["strut.stroke"], d["strut.gas_force"]),
            "amplitude": float(0.5 * np.ptp(d["upper.position"])),
            "stroke_amplitude": float(0.5 * np.ptp(d["strut.stroke"])),
        }
    else:
        m = {}
    return Outcome(
        case=case,
        metrics=m,
        data=data,
        params=p,
        calculated=result.calculated,
        elapsed=result.elapsed,
        steps=result.steps,
        warnings=result.warnings,
    )


def run_one(case, model=None, tolerance=TOLERANCE) -> Outcome:
    model = model or _MODEL
    t0 = time.perf_counter()
    try:
        return reduce(case, fmu.simulate(model, case, tolerance))
    except Exception as e:  # reported per case; the other cases go on
        msg = (
            str(e)
            if isinstance(e, fmu.FmuError)
            else f"{type(e).__name__}: {e}\n{traceback.format_exc()}"
        )
        return Outcome(case=case, error=msg, elapsed=time.perf_counter() - t0)


def _init_worker(fmu_path, unzipdir):
    global _MODEL
    _MODEL = fmu.Model(fmu_path, unzipdir=unzipdir)


def _work(args):
    index, case, tolerance = args
    return index, run_one(case, tolerance=tolerance)


def progress_line(i: int, n: int, out: Outcome) -> str:
    c = out.case
    head = f"[{i:{len(str(n))}d}/{n}] {c.study:<7} {c.config:<6} {c.key:<18}"
    if not out.ok:
        return f"{head} FAILED after {out.elapsed:5.2f} s: {out.error.splitlines()[0]}"
    m = out.metrics
    if c.study == "landing":
        info = (
            f"N_pk {m['load_factor_peak']:.3f}  s_pk {m['stroke_peak'] * 1e3:.1f} mm  "
            f"eta {m['efficiency']:.3f}"
        )
    elif c.study == "bump":
        info = f"dN_max {m['delta_n_max']:.3f}  lift-off {'yes' if m['lift_off'] else 'no'}"
    elif c.study == "sine":
        info = f"T {m['T']:.4f}  settling {m['settling_change'] * 100:+.2f} %"
    elif "heave_frequency" in m:
        info = f"f {m['heave_frequency']:.4f} Hz  K {m['static_stiffness'] / 1e3:.1f} kN/m"
    else:
        info = f"s_s {m.get('stroke_end', float('nan')) * 1e3:.3f} mm"
    return f"{head} {out.elapsed:6.2f} s  {out.steps:7d} steps  {info}"


def run_cases(
    cases, model: fmu.Model, jobs: int = 1, tolerance=TOLERANCE, stream=sys.stdout
) -> list:
    """Run every case (in `jobs` processes), printing one progress line per finished case.
    Returns the outcomes in the order of `cases`."""
    n = len(cases)
    outcomes = [None] * n
    order = sorted(range(n), key=lambda i: -cases[i].cost)  # longest first: better balance
    done = 0
    if jobs <= 1 or n <= 1:
        for i in order:
            outcomes[i] = run_one(cases[i], model, tolerance)
            done += 1
            print(progress_line(done, n, outcomes[i]), file=stream, flush=True)
        return outcomes
    methods = mp.get_all_start_methods()
    ctx = mp.get_context("fork" if "fork" in methods else "spawn")
    with ctx.Pool(
        processes=jobs, initializer=_init_worker, initargs=(model.path, model.unzipdir)
    ) as pool:
        for i, out in pool.imap_unordered(_work, [(i, cases[i], tolerance) for i in order]):
            outcomes[i] = out
            done += 1
            print(progress_line(done, n, out), file=stream, flush=True)
    return outcomes


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)
