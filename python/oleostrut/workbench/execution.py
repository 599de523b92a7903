"""Sweeps as Dask tasks: the cluster, the worker's reused FMU instances, batches written as a
Parquet dataset (one file per batch), resume, and the progress line.

* ``open_client``: a ``distributed.LocalCluster`` on this machine (one single-threaded worker
  process per core, on 127.0.0.1) unless a scheduler address is given.
* The FMU travels as bytes, scattered once to every worker (no shared file system needed); each
  worker process extracts it once and keeps one ``DropRunner`` (one FMU instance, fmi2Reset
  between runs) per FMU content for its lifetime.
* ``sweep``: the cases are split into batches; each batch is one task whose key is the hash of its
  case ids. The client writes each finished batch as ``parts/<key>.parquet`` (written to a
  temporary name, then renamed, so a part is complete or absent). A sweep first reads the ids in
  the parts already there and runs only the missing cases: an interrupted sweep resumes. When a
  worker dies, the scheduler re-runs its unfinished tasks on the others, and a batch is written
  only once, when its result arrives.
"""

from __future__ import annotations

import glob
import hashlib
import importlib
import importlib.util
import logging
import os
import sys
import threading
import time
import traceback

import pyarrow as pa
import pyarrow.parquet as pq

#: case kind -> "module:function(runner, case) -> dict" (evaluated on the workers)
EVALUATORS = {
    "drop": "oleostrut.workbench.certify:evaluate",
    "design": "oleostrut.workbench.optimise:evaluate",
    "limit": "oleostrut.workbench.certify:evaluate_limit",
    "airframe": "oleostrut.workbench.airframe:evaluate",
}

# -- worker side -----------------------------------------------------------------------------

_RUNNERS: dict = {}
_LOCK = threading.Lock()
_LOADS = [0]  # FMU loads (extract + instantiate) in this process


class FmuBlob:
    """The FMU's bytes and their hash (the key of the workers' cache)."""

    def __init__(self, path: str):
        with open(path, "rb") as f:
            self.data = f.read()
        self.key = hashlib.sha256(self.data).hexdigest()[:16]


def runner(blob: FmuBlob):
    """This process's DropRunner of this FMU, created on first use and then reused."""
    from .drops import DropRunner

    with _LOCK:
        r = _RUNNERS.get(blob.key)
        if r is None:
            path = os.path.join(_scratch(), f"{blob.key}.fmu")
            if not os.path.isfile(path):
                with open(path + ".tmp", "wb") as f:
                    f.write(blob.data)
                os.replace(path + ".tmp", path)
            r = _RUNNERS[blob.key] = DropRunner(path)
            _LOADS[0] += 1
        return r


def _scratch() -> str:
    d = os.path.join(
        os.environ.get("TMPDIR", "/tmp"), f"oleostrut-workbench-{os.getuid()}-{os.getpid()}"
    )
    os.makedirs(d, exist_ok=True)
    return d


def _evaluator(kind: str):
    module, name = EVALUATORS[kind].split(":")
    return getattr(importlib.import_module(module), name)


def run_batch(cases, blob: FmuBlob) -> list[dict]:
    """One task: every case of the batch on this worker's FMU instance; one row per case (an
    ``error`` column says why a case failed; the others go on)."""
    r = runner(blob)
    rows = []
    for case in cases:
        t0 = time.perf_counter()
        runs0 = r.runs
        try:
            row = _evaluator(case.kind)(r, case)
            row["error"] = ""
        except Exception as e:  # reported in the row, the sweep goes on
            row = {"error": f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=3)}"}
        row.update(
            id=case.id,
            kind=case.kind,
            runs=r.runs - runs0,
            elapsed=time.perf_counter() - t0,
            worker_pid=os.getpid(),
            fmu_loads=_LOADS[0],
        )
        rows.append(row)
    return rows


def map_batch(func, xs, blob: FmuBlob) -> list:
    """One task of an optimiser generation: func(x) for each x, with this worker's runner."""
    r = runner(blob)
    return [func(x, r) for x in xs]


# -- client side -----------------------------------------------------------------------------


def open_client(scheduler: str | None = None, workers: int | None = None, quiet=True):
    """A distributed.Client: on ``scheduler`` if given, else on a new local cluster of
    ``workers`` single-threaded processes (default: the CPUs). Returns (client, dashboard or
    None)."""
    from distributed import Client, LocalCluster

    # Dask serves its dashboard only with Bokeh, which the pinned environment leaves out.
    has_bokeh = importlib.util.find_spec("bokeh") is not None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            # Loopback, a free port: the HTTP server (dashboard with Bokeh) never collides.
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR if quiet else logging.WARNING,
        )
        client = Client(cluster)
    services = client.scheduler_info().get("services", {})
    # A remote scheduler's own environment decides whether it serves a dashboard.
    serves = "dashboard" in services and (has_bokeh or bool(scheduler))
    dashboard = client.dashboard_link if serves else None
    return client, dashboard


def close_client(client) -> None:
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def share_fmu(client, fmu_path: str):
    """The FMU's bytes on every worker (one future; hash=False: a released copy of the same bytes
    cannot take it down with it)."""
    return client.scatter(FmuBlob(fmu_path), broadcast=True, hash=False)


def batch_key(cases) -> str:
    h = hashlib.sha256("\n".join(c.id for c in cases).encode()).hexdigest()[:20]
    return f"batch-{cases[0].kind}-{h}"


def done_ids(parts_dir: str) -> set:
    ids: set = set()
    for path in sorted(glob.glob(os.path.join(parts_dir, "*.parquet"))):
        ids.update(pq.read_table(path, columns=["id"]).column("id").to_pylist())
    return ids


def read_parts(parts_dir: str, ids=None) -> pa.Table:
    """Every row of the parts (``ids``: only those cases), as one table."""
    tables = [pq.read_table(p) for p in sorted(glob.glob(os.path.join(parts_dir, "*.parquet")))]
    if not tables:
        return pa.table({"id": pa.array([], pa.string())})
    table = pa.concat_tables(tables, promote_options="default")
    if ids is not None:
        keep = set(ids)
        mask = pa.array([i in keep for i in table.column("id").to_pylist()])
        table = table.filter(mask)
    return table


def _write_part(parts_dir: str, key: str, rows: list[dict]) -> None:
    path = os.path.join(parts_dir, key + ".parquet")
    tmp = path + f".{os.getpid()}.tmp"
    # from_pylist takes its columns from the first row: give it every row's keys.
    keys = list(dict.fromkeys(k for r in rows for k in r))
    pq.write_table(pa.Table.from_pylist([{k: r.get(k) for k in keys} for r in rows]), tmp)
    os.replace(tmp, path)


class Progress:
    """``label: done/total  rate cases/s  ETA`` on stderr: rewritten in place on a terminal, a line
    every few seconds otherwise."""

    def __init__(self, label: str, total: int, stream=None, every: float = 5.0):
        self.label, self.total, self.done = label, total, 0
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.t0 = self.last = time.perf_counter()
        self.every = every

    def rate(self) -> float:
        dt = time.perf_counter() - self.t0
        return self.done / dt if dt > 0 else 0.0

    def line(self) -> str:
        rate = self.rate()
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        eta = f"{int(left // 60)}:{int(left % 60):02d}" if left == left else "?"
        pct = 100.0 * self.done / self.total if self.total else 100.0
        return (
            f"{self.label}: {self.done}/{self.total} cases ({pct:3.0f} %)  "
            f"{rate:7.1f} cases/s  ETA {eta}"
        )

    def update(self, n: int) -> None:
        self.done += n
        now = time.perf_counter()
        if self.tty:
            self.stream.write("\r" + self.line())
            self.stream.flush()
        elif now - self.last >= self.every or self.done == self.total:
            print(self.line(), file=self.stream, flush=True)
            self.last = now

    def finish(self) -> None:
        if self.tty:
            self.stream.write("\n")
        elapsed = time.perf_counter() - self.t0
        print(
            f"{self.label}: {self.done} cases in {elapsed:.1f} s ({self.rate():.1f} cases/s)",
            file=self.stream,
            flush=True,
        )


def sweep(
    client,
    cases,
    fmu_path: str,
    out_dir: str,
    batch_size: int = 25,
    label: str = "sweep",
    progress: bool = True,
    max_batches: int | None = None,
    on_batch=None,
) -> pa.Table:
    """Run the cases that ``out_dir/parts`` does not hold yet, a batch per task, and return the
    table of all ``cases`` (one row each, in their order). ``max_batches`` stops after that many
    batches (an interrupted sweep, for tests); ``on_batch(n_done, rows)`` is called after each
    batch is written."""
    from distributed import as_completed

    parts_dir = os.path.join(out_dir, "parts")
    os.makedirs(parts_dir, exist_ok=True)
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        raise ValueError("the case list has duplicates")
    have = done_ids(parts_dir)
    todo = [c for c in cases if c.id not in have]
    # One kind per batch (an airframe case costs a hundred drops).
    batches = []
    for kind in dict.fromkeys(c.kind for c in todo):
        same = [c for c in todo if c.kind == kind]
        size = batch_size if kind != "airframe" else 1
        batches += [same[i : i + size] for i in range(0, len(same), size)]
    if max_batches is not None:
        batches = batches[:max_batches]
    bar = Progress(label, len(todo)) if progress else None
    if have and progress:
        print(f"{label}: {len(cases) - len(todo)} of {len(cases)} cases already done in {out_dir}")
    if batches:
        blob = share_fmu(client, fmu_path)
        futures = [
            client.submit(run_batch, b, blob, key=batch_key(b), pure=False, retries=2)
            for b in batches
        ]
        written = 0
        for fut in as_completed(futures):
            rows = fut.result()
            _write_part(parts_dir, fut.key, rows)
            written += 1
            if bar:
                bar.update(len(rows))
            if on_batch:
                on_batch(written, rows)
        if bar:
            bar.finish()
    table = read_parts(parts_dir, ids)
    order = {i: k for k, i in enumerate(ids)}
    got = table.column("id").to_pylist()
    if len(got) != len(set(got)):
        raise RuntimeError(f"{out_dir}: a case appears more than once in the parts")
    idx = sorted(range(len(got)), key=lambda k: order[got[k]])
    return table.take(pa.array(idx, pa.int64()))


def parallel_map(client, func, xs, fmu_path: str, batch_size: int = 8, blob=None) -> list:
    """func(x, runner) for every x, as Dask tasks of ``batch_size``; results in order."""
    blob = blob or share_fmu(client, fmu_path)
    chunks = [xs[i : i + batch_size] for i in range(0, len(xs), batch_size)]
    futures = [client.submit(map_batch, func, c, blob, pure=False, retries=2) for c in chunks]
    out: list = []
    for part in client.gather(futures):
        out.extend(part)
    return out
