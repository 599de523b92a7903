"""Command line: run the studies of docs/oleostrut.md §8 on OleoStrut.fmu and write the report
folder.

    oleostrut report [--studies landing,bump,sine,checks] [--configs single,double]
        [--out out/report] [--set [CONFIG:]NAME=VALUE ...] [--fmu target/fmu/OleoStrut.fmu]
        [--quick] [--jobs N] [--frequencies F1,F2,...] [--amplitudes Z1,Z2]
        [--crosscheck-dir DIR | --no-crosscheck]

``--set`` overrides a parameter (start value) for every configuration, or for one with a prefix:
``--set gas.primary.pressure=4e6``, ``--set double:gas.secondary.pressure=9e6``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time

from .. import configurations, fmu, paths
from . import config, crosscheck, report, runner, scenarios

DEFAULT_OUT = os.path.join(paths.OUT, "report")


def _list(kind, allowed=None):
    def parse(text):
        items = [x.strip() for x in text.split(",") if x.strip()]
        if allowed is not None:
            bad = [x for x in items if x not in allowed]
            if bad:
                raise argparse.ArgumentTypeError(
                    f"unknown {kind}: {', '.join(bad)} (choose from {', '.join(allowed)})"
                )
        return items

    return parse


def _floats(text):
    try:
        vals = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a list of numbers: {text!r}") from None
    if not vals or any(v <= 0 for v in vals):
        raise argparse.ArgumentTypeError(f"expected positive numbers: {text!r}")
    return vals


def _override(text):
    target, sep, value = text.partition("=")
    if not sep or not target:
        raise argparse.ArgumentTypeError(f"expected [CONFIG:]NAME=VALUE, got {text!r}")
    cfg, colon, name = target.rpartition(":")
    if colon and cfg not in configurations.CONFIGS:
        raise argparse.ArgumentTypeError(f"unknown configuration {cfg!r} in {text!r}")
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r} in {text!r}") from None
    return (cfg or None), name.strip(), number


def parser():
    ap = paths.command_parser("report", __doc__)
    ap.add_argument(
        "--studies",
        type=_list("study", config.STUDIES + ("none",)),
        default=list(config.STUDIES),
        help="comma-separated: landing, bump, sine, checks (default: all); none = cross-check only",
    )
    ap.add_argument(
        "--configs",
        type=_list("configuration", tuple(configurations.CONFIGS)),
        default=list(configurations.CONFIGS),
        help="comma-separated: single, double (default: both)",
    )
    ap.add_argument("--out", default=DEFAULT_OUT, help="report folder (default: out/report)")
    configurations.add_set_option(
        ap,
        dest="overrides",
        type=_override,
        metavar="[CONFIG:]NAME=VALUE",
        help="parameter start value (repeatable)",
    )
    ap.add_argument(
        "--quick",
        action="store_true",
        help=f"reduced sine grid for CI: f = {', '.join(f'{f:g}' for f in config.SINE_QUICK)} Hz",
    )
    ap.add_argument(
        "--frequencies", type=_floats, help="sine frequencies in Hz (replaces the grid)"
    )
    ap.add_argument("--amplitudes", type=_floats, help="sine amplitudes Z in m (default 0.02,0.05)")
    ap.add_argument(
        "--jobs", type=int, default=runner.default_jobs(), help="worker processes (default: CPUs)"
    )
    ap.add_argument(
        "--tolerance",
        type=float,
        default=configurations.TOLERANCE,
        help="FMU relative tolerance (1e-6)",
    )
    ap.add_argument(
        "--crosscheck-dir",
        default=None,
        help="where the FMI cross-check layout goes (default: <FMU folder>/crosscheck)",
    )
    ap.add_argument(
        "--no-crosscheck", action="store_true", help="do not write the cross-check artefacts"
    )
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    t_start = time.perf_counter()
    studies = [s for s in args.studies if s != "none"]
    grid = config.QUICK if args.quick else config.FULL
    sine = grid.sine
    if args.frequencies:
        sine = dataclasses.replace(sine, frequencies=tuple(sorted(args.frequencies)))
    if args.amplitudes:
        sine = dataclasses.replace(sine, amplitudes=tuple(sorted(args.amplitudes)))
    grid = dataclasses.replace(grid, sine=sine)

    try:
        model = fmu.Model(args.fmu)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    try:
        overrides = {c: {} for c in args.configs}
        for cfg, name, value in args.overrides:
            for c in [cfg] if cfg else args.configs:
                if c in overrides:
                    overrides[c][name] = value
        for c, ov in overrides.items():
            try:
                overrides[c] = model.check_start_values(ov)
            except ValueError as e:
                print(f"error: --set: {e}", file=sys.stderr)
                return 2

        info = None
        if not args.no_crosscheck:
            xdir = args.crosscheck_dir or os.path.join(os.path.dirname(model.path), "crosscheck")
            info = crosscheck.write(model, xdir)
            print(f"cross-check artefacts: {info['dir']}", flush=True)

        if not studies:
            return 0
        cases = scenarios.all_cases(studies, args.configs, overrides, grid)
        jobs = max(1, min(args.jobs, len(cases)))
        print(
            f"OleoStrut studies: {len(cases)} runs ({', '.join(studies)}; "
            f"{', '.join(args.configs)}) "
            f"on {jobs} process(es), FMU {model.path}",
            flush=True,
        )
        t_runs = time.perf_counter()
        outcomes = runner.run_cases(cases, model, jobs=jobs, tolerance=args.tolerance)
        wall = time.perf_counter() - t_runs
        import fmpy

        settings = {
            "fmu": model.path,
            "guid": model.md.guid,
            "generation_tool": model.md.generationTool,
            "fmpy_version": fmpy.__version__,
            "tolerance": args.tolerance,
            "studies": studies,
            "configs": args.configs,
            "grid": "quick" if args.quick else "full",
            "frequencies": list(grid.sine.frequencies),
            "amplitudes": list(grid.sine.amplitudes),
            "steps_per_period": grid.sine.steps_per_period,
            "overrides": overrides,
            "cases": len(cases),
            "jobs": jobs,
            "wall_time": wall,
            "cpu_time": sum(o.elapsed for o in outcomes),
            "command": " ".join(sys.argv),
        }
        res = report.write(outcomes, model, settings, args.out, info)
        failed = res["failures"]
        print(
            f"wrote {len(res['files'])} files to {os.path.abspath(args.out)} "
            f"(runs {wall:.1f} s, total {time.perf_counter() - t_start:.1f} s)"
        )
        for c in res["conclusions"]:
            print(f"  {c['id']:<17} {c['verdict']}")
        if failed:
            print(f"error: {len(failed)} run(s) failed", file=sys.stderr)
            return 1
        return 0
    finally:
        model.close()
