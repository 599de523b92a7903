"""Throughput of the workbench's sweeps, end to end (Dask local cluster, batches, Parquet parts):
limit-drop cases per second per core at 1 and 2 workers, and certification cases (limit drop with
lift, the effective-mass iteration, the reserve drop) per second. Every drop runs at the 1 ms
communication steps of the studies, so its peaks are those of the 1 ms runs (they are the same
samples; tests/workbench/test_certify.py).

    .venv/bin/python scripts/workbench-benchmark.py [--cases N] [--out DIR]
"""

import argparse
import dataclasses
import os
import shutil
import tempfile
import time

from oleostrut import configurations, paths
from oleostrut.workbench import cases, drops, execution


def limit_cases(n):
    base = cases.load(cases.builtin("default")).cases
    out = []
    for k in range(n):
        c = base[k % len(base)]
        # Distinct cases: a temperature offset per repetition of the matrix.
        out.append(dataclasses.replace(c, kind="limit", temperature=c.temperature + k // len(base)))
    return out


def in_process(fmu, n=300):
    r = drops.DropRunner(fmu)
    values = drops.landing_values(configurations.DOUBLE_STAGE, 3500.0, 3.05, 2 / 3)
    t0 = time.perf_counter()
    for _ in range(n):
        drops.first_compression(r, values)
    dt = time.perf_counter() - t0
    r.close()
    return n / dt


def run(fmu, todo, workers, batch, label):
    out = tempfile.mkdtemp(prefix="wb-bench-")
    client, _ = execution.open_client(workers=workers)
    try:
        # Warm-up: every worker loads the FMU once (not part of a long sweep's rate).
        execution.sweep(client, todo[: 2 * workers], fmu, out, batch, progress=False)
        shutil.rmtree(out)
        t0 = time.perf_counter()
        execution.sweep(client, todo, fmu, out, batch, progress=False)
        dt = time.perf_counter() - t0
    finally:
        execution.close_client(client)
        shutil.rmtree(out, ignore_errors=True)
    rate = len(todo) / dt
    print(
        f"{label:34s} {workers} worker(s): {len(todo):5d} cases in {dt:6.2f} s = "
        f"{rate:7.1f} cases/s = {rate / workers:7.1f} cases/s/core"
    )
    return rate


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=2000)
    ap.add_argument("--fmu", default=os.environ.get("OLEOSTRUT_FMU") or paths.DEFAULT_FMU)
    args = ap.parse_args()
    print(f"cores: {os.cpu_count()}")
    print(f"in process, one drop (no Dask)      : {in_process(args.fmu):7.1f} drops/s")
    limits = limit_cases(args.cases)
    r1 = run(args.fmu, limits, 1, 200, "limit drops (29.725, lift direct)")
    r2 = run(args.fmu, limits, 2, 200, "limit drops (29.725, lift direct)")
    certs = cases.load(cases.builtin("default")).cases
    c1 = run(args.fmu, certs, 1, 10, "certification cases (725 + 727)")
    c2 = run(args.fmu, certs, 2, 10, "certification cases (725 + 727)")
    # On 2 cores the scheduler and the client share the cores with the workers, so the light
    # limit drops cannot show the workers' scaling; the heavier certification cases can. The
    # projection takes one worker's rate per core and the certification cases' efficiency.
    eff = c2 / (2 * c1)
    print(
        f"scaling 1 -> 2 workers: limit drops {r2 / r1:.2f}x, certification cases "
        f"{c2 / c1:.2f}x (parallel efficiency {eff:.2f})"
    )
    for n in (4, 16, 64):
        print(
            f"projection, {n} machines x 2 cores: {n * 2 * r1 * eff:9.0f} limit drops/s, "
            f"{n * 2 * c1 * eff:8.0f} certification cases/s (one client must take the rows)"
        )


if __name__ == "__main__":
    main()
