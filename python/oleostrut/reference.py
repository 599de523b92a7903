"""``oleostrut reference``: the committed reference results in tests/reference/ (like the
Reference-FMUs' ``<model>_ref.csv``), checked against the built FMU or rewritten.

    oleostrut reference            compare the FMU with tests/reference/*.csv (exit 1 beyond BOUND)
    oleostrut reference --write    simulate and rewrite tests/reference/*.csv
    oleostrut reference --measure  the FMU's step-size and tolerance error, which BOUND rests on

Each reference is one run through the studies' driver (fmu.simulate) at 1 ms communication
steps and the default experiment's tolerance (1e-6):

* ``OleoStrut_ref.csv``: the default experiment (the §8.2 landing of the double stage at the FMU's
  defaults: touchdown at 3.05 m/s, rotor lift 2/3, 1.5 s);
* ``OleoStrut_bump_ref.csv``: the semi-prepared bump of §8.3 (H = 53.2 mm, L = 0.6096 m at 3 m/s
  from t0 = 0.2 s), double stage, from static equilibrium without lift, 3 s.

The deviation of a run from a reference is, per variable, max |y - y_ref| / max |y_ref| over the
run (each variable on the scale of its own peak), and the largest of these is compared with BOUND.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass

import numpy as np

from . import fmu, paths, roads
from .configurations import STATIC
from .studies import crosscheck, scenarios

# The key outputs (the FMI cross-check rules recommend at most 10).
VARIABLES = crosscheck.REF_VARIABLES

# Largest deviation allowed, relative to each variable's peak (see tests/reference/README.md and
# `oleostrut reference --measure`): a small factor above the FMU's own integration error at the
# default tolerance, measured against tolerance 1e-10 and communication step 0.1 ms.
BOUND = 2e-4


@dataclass(frozen=True)
class Reference:
    name: str  # file name in tests/reference
    description: str
    stop: float
    road: roads.Road
    start_values: tuple = ()  # (name, value) pairs

    def case(self, step: float = 1e-3, outputs=VARIABLES) -> scenarios.Case:
        return scenarios.Case(
            "reference",
            "double",
            self.name,
            dict(self.start_values),
            self.road,
            self.stop,
            step,
            tuple(outputs),
        )


REFERENCES = (
    Reference("OleoStrut_ref.csv", "the default experiment (§8.2 landing)", 1.5, roads.Road()),
    Reference(
        "OleoStrut_bump_ref.csv",
        "the semi-prepared bump (§8.3) from static equilibrium, no lift",
        3.0,
        roads.SEMI_PREPARED,
        (("initial.condition", STATIC), ("lift_fraction", 0.0)),
    ),
)


def simulate(model: fmu.Model, ref: Reference, step: float = 1e-3, tolerance: float | None = None):
    """One run of a reference's experiment; ``tolerance`` defaults to the default experiment's."""
    tol = tolerance or model.default_experiment["tolerance"]
    return fmu.simulate(model, ref.case(step), tolerance=tol).data


def read(path: str) -> np.ndarray:
    """A reference CSV as a structured array (names without their quotes)."""
    with open(path) as f:
        names = [n.strip().strip('"') for n in f.readline().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    out = np.empty(data.shape[0], dtype=[(n, float) for n in names])
    for i, n in enumerate(names):
        out[n] = data[:, i]
    return out


def deviation(run, ref) -> dict[str, float]:
    """Per variable: max |run - ref| / max |ref| (both on the same time grid)."""
    if run.size != ref.size or not np.allclose(run["time"], ref["time"], rtol=0, atol=1e-9):
        raise ValueError("the run and the reference have different time grids")
    out = {}
    for n in ref.dtype.names[1:]:
        scale = float(np.max(np.abs(ref[n]))) or 1.0
        out[n] = float(np.max(np.abs(run[n] - ref[n]))) / scale
    return out


def at_times(data, times):
    """The samples of a (finer) run at the given times, which must be on its grid."""
    i = np.clip(np.searchsorted(data["time"], times - 1e-9), 0, data.size - 1)
    if not np.allclose(data["time"][i], times, rtol=0, atol=1e-9):
        raise ValueError("the times are not on the run's grid")
    return data[i]


def measure(model: fmu.Model, stream=sys.stdout) -> dict:
    """The FMU's error at the reference settings (h = 1 ms, tolerance 1e-6): against the same run
    at h = 0.1 ms, at tolerance 1e-10, and at both. Returns {reference: {what: max deviation}}."""
    results = {}
    for ref in REFERENCES:
        base = simulate(model, ref)
        t = base["time"]
        runs = {
            "h 1e-4": at_times(simulate(model, ref, step=1e-4), t),
            "tol 1e-10": simulate(model, ref, tolerance=1e-10),
            "h 1e-4, tol 1e-10": at_times(simulate(model, ref, 1e-4, 1e-10), t),
            "tol 1e-8": simulate(model, ref, tolerance=1e-8),
        }
        results[ref.name] = {}
        for what, run in runs.items():
            dev = deviation(base, run)
            worst = max(dev, key=dev.get)
            results[ref.name][what] = dev[worst]
            print(
                f"{ref.name}: vs {what:<18} max deviation {dev[worst]:.2e} ({worst})", file=stream
            )
    return results


def parser() -> argparse.ArgumentParser:
    ap = paths.command_parser("reference", __doc__)
    ap.add_argument("--dir", default=paths.REFERENCE_DIR, help="default: tests/reference")
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--write", action="store_true", help="rewrite the reference files")
    group.add_argument(
        "--measure", action="store_true", help="measure the FMU's step-size and tolerance error"
    )
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        model = fmu.Model(args.fmu)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    with model:
        if args.measure:
            measure(model)
            print(f"bound: {BOUND:.0e} of each variable's peak")
            return 0
        status = 0
        for ref in REFERENCES:
            path = os.path.join(args.dir, ref.name)
            data = simulate(model, ref)
            if args.write:
                os.makedirs(args.dir, exist_ok=True)
                crosscheck.write_csv(path, data, VARIABLES, fmt="{:.12g}".format)
                print(f"wrote {os.path.relpath(path)} ({data.size} rows, {ref.description})")
                continue
            dev = deviation(data, read(path))
            worst = max(dev, key=dev.get)
            ok = dev[worst] <= BOUND
            status |= not ok
            print(
                f"{ref.name}: max deviation {dev[worst]:.2e} of the peak ({worst}), "
                f"bound {BOUND:.0e}: {'ok' if ok else 'FAILED'}"
            )
        return int(status)


if __name__ == "__main__":
    sys.exit(main())
