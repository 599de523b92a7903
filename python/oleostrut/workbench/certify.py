"""``oleostrut certify``: the drop-test envelope of 14 CFR / CS 29.725 (limit drop) and 29.727
(reserve-energy drop) over a case matrix (docs/oleostrut.md §17).

    oleostrut certify                       the default matrix (200 cases)
    oleostrut certify --quick               the reduced matrix of CI (12 cases)
    oleostrut certify --matrix FILE.toml    your own (format: oleostrut.workbench.cases)
    oleostrut certify --scheduler tcp://HOST:8786   on an existing Dask cluster

Each case is a weight, a limit drop height (or sink speed), a rotor lift and a gas temperature:
the charge serviced at the servicing temperature is brought to the case's temperature
(isochoric ideal gas), then the limit drop is run with the lift applied directly and as the
effective mass W_e of 29.725(d), and the reserve-energy drop at 1.5 h with 1.5 times the lift.
One row per case goes to the table (Parquet and CSV), and the report (Markdown and HTML) shows the
envelope. A run resumes: cases already in OUT/parts are not run again (--fresh: start over).
"""

from __future__ import annotations

import os
import shutil
import sys
import time

from .. import paths
from . import cases as casefile
from . import drops, execution, temperature


def evaluate(runner, case) -> dict:
    """The row of one certification case (a DropCase)."""
    charge = temperature.charge_at(case.charge(), case.temperature, case.servicing_temperature)
    lim = drops.limit_drop(runner, charge, case.weight, case.drop_height, case.lift)
    res = drops.reserve_drop(
        runner,
        charge,
        case.weight,
        case.drop_height,
        case.lift,
        case.reserve_height_factor,
        case.reserve_lift_factor,
    )
    c = case.criteria
    d = lim["direct"]
    lf_margin = c.limit_load_factor - max(lim["n_725"], lim["n_direct"])
    limit_stroke_margin = d["stroke_margin"] - c.limit_stroke_margin
    reserve_margin = res["stroke_margin"] - c.reserve_stroke_margin
    pass_limit = lf_margin >= 0 and limit_stroke_margin >= 0
    pass_reserve = reserve_margin >= 0
    return {
        "config": case.config,
        "weight": case.weight,
        "drop_height": case.drop_height,
        "sink_speed": lim["sink_speed"],
        "lift": case.lift,
        "temperature": case.temperature,
        "servicing_temperature": case.servicing_temperature,
        "primary_pressure": charge["gas.primary.pressure"],
        "secondary_pressure": charge.get("gas.secondary.pressure", float("nan")),
        # 29.725, lift applied directly
        "strut_force_peak": d["force_peak"],
        "tire_force_peak": d["tire_force_peak"],
        "stroke_peak": d["stroke_peak"],
        "stroke_margin": d["stroke_margin"],
        "efficiency": d["efficiency"],
        "t_peak": d["t_pk"],
        "secondary_opened": d["secondary_opened"],
        "n_direct": lim["n_direct"],
        # 29.725(d), (e), effective mass
        "effective_mass": lim["effective_mass"],
        "travel": lim["travel"],
        "n_j": lim["n_j"],
        "n_725": lim["n_725"],
        "n_ratio": lim["n_725"] / lim["n_direct"],
        "effective_strut_force_peak": lim["effective"]["force_peak"],
        "effective_stroke_peak": lim["effective"]["stroke_peak"],
        "we_iterations": lim["iterations"],
        # 29.727
        "reserve_drop_height": res["height"],
        "reserve_lift": res["lift"],
        "reserve_strut_force_peak": res["force_peak"],
        "reserve_tire_force_peak": res["tire_force_peak"],
        "reserve_stroke_peak": res["stroke_peak"],
        "reserve_stroke_margin": res["stroke_margin"],
        "reserve_n": res["n"],
        "reserve_efficiency": res["efficiency"],
        # verdicts
        "load_factor_limit": c.limit_load_factor,
        "load_factor_margin": lf_margin,
        "pass_limit": bool(pass_limit),
        "pass_reserve": bool(pass_reserve),
        "passed": bool(pass_limit and pass_reserve),
        # The smallest margin as a fraction: of the load-factor limit, of the usable stroke.
        "margin": min(
            lf_margin / c.limit_load_factor,
            limit_stroke_margin / runner.defaults["strut.stroke_max"],
            reserve_margin / runner.defaults["strut.stroke_max"],
        ),
    }


def evaluate_limit(runner, case) -> dict:
    """One limit drop with the lift applied directly (a LimitCase): the unit of the throughput
    benchmark."""
    charge = temperature.charge_at(case.charge(), case.temperature, case.servicing_temperature)
    g = runner.defaults["gravity"]
    values = drops.landing_values(
        charge, case.weight, drops.sink_speed(case.drop_height, g), case.lift
    )
    m = drops.first_compression(runner, values)
    return {
        "strut_force_peak": m["force_peak"],
        "tire_force_peak": m["tire_force_peak"],
        "stroke_peak": m["stroke_peak"],
        "accel_peak": m["accel_peak"],
        "efficiency": m["efficiency"],
        "n_direct": m["accel_peak"] / g + 1.0,
    }


def parser():
    ap = paths.command_parser("certify", __doc__)
    ap.add_argument("--matrix", help="case-matrix TOML file (default: the package's default.toml)")
    ap.add_argument("--quick", action="store_true", help="the reduced matrix quick.toml")
    ap.add_argument("--out", default=os.path.join(paths.OUT, "certify"), help="output folder")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler")
    ap.add_argument("--workers", type=int, help="local cluster: worker processes (default: CPUs)")
    ap.add_argument("--batch-size", type=int, default=10, help="cases per Dask task")
    ap.add_argument("--fresh", action="store_true", help="discard earlier results in --out")
    ap.add_argument("--no-report", action="store_true", help="tables only")
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    path = args.matrix or casefile.builtin("quick" if args.quick else "default")
    try:
        matrix = casefile.load(path)
    except (OSError, ValueError) as e:
        print(f"oleostrut certify: {e}", file=sys.stderr)
        return 2
    missing = sorted(
        {
            c.scenario
            for c in matrix.airframe
            if not os.path.isfile(os.path.join(c.ssp_dir, c.scenario + ".ssp"))
        }
    )
    if missing:
        matrix.warnings.append(
            f"airframe cases left out: no package for {', '.join(missing)} in target/ssp "
            "(build them with: oleostrut ssp, or bash scripts/cosim.sh)"
        )
        matrix.airframe = [c for c in matrix.airframe if c.scenario not in missing]
    for w in matrix.warnings:
        print(f"warning: {w}", file=sys.stderr)
    fmu_path = os.environ.get("OLEOSTRUT_FMU") if args.fmu == paths.DEFAULT_FMU else None
    fmu_path = fmu_path or args.fmu
    if not os.path.isfile(fmu_path):
        print(f"oleostrut certify: {fmu_path} not found (scripts/build-fmu.sh)", file=sys.stderr)
        return 2
    if args.fresh:
        shutil.rmtree(os.path.join(args.out, "parts"), ignore_errors=True)
    print(
        f"{matrix.title}: {len(matrix.cases)} drop cases and {len(matrix.airframe)} airframe "
        f"cases from {path}"
    )
    t0 = time.perf_counter()
    client, dashboard = execution.open_client(args.scheduler, args.workers)
    try:
        n_workers = len(client.scheduler_info()["workers"])
        print(f"Dask: {n_workers} workers at {client.scheduler.address}")
        print(f"dashboard: {dashboard}" if dashboard else "dashboard: none (no Bokeh)")
        table = execution.sweep(
            client, matrix.all_cases, fmu_path, args.out, args.batch_size, label="certify"
        )
    finally:
        execution.close_client(client)
    from . import report

    written = report.write_certification(table, matrix, args.out, with_report=not args.no_report)
    rows = table.to_pylist()
    failed = [r for r in rows if r["error"]]
    drops_ = [r for r in rows if r["kind"] == "drop"]
    passed = sum(r["passed"] for r in drops_ if not r["error"])
    print(f"{passed} of {len(drops_)} drop cases pass 29.725 and 29.727 ({len(failed)} errors)")
    print(f"wrote {', '.join(written)} in {time.perf_counter() - t0:.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
