"""Sweeps on an external Dask cluster (a scheduler and two workers started as separate processes
on 127.0.0.1): the results equal the same cases run in this process; killing a worker in the
middle of a sweep still completes it with every case exactly once and the same results; an
interrupted sweep resumes with only the missing cases."""

from __future__ import annotations

import dataclasses
import os
import signal

import pytest

from oleostrut.workbench import certify, execution


def cases_of(matrix, n_temps=6):
    """The quick matrix at more temperatures: 2 x 2 x n_temps cases."""
    temps = [-40.0 + 95.0 * k / (n_temps - 1) for k in range(n_temps)]
    base = {(c.weight, c.drop_height, c.lift): c for c in matrix.cases}
    return [dataclasses.replace(c, temperature=t) for c in base.values() for t in temps]


def local_rows(runner, cases):
    return {c.id: certify.evaluate(runner, c) for c in cases}


def same(table, expected):
    """Every row has exactly the values of the in-process run (the columns of where and how fast
    it ran, which ``certify.evaluate`` does not return, are not compared)."""
    rows = table.to_pylist()
    assert [r["id"] for r in rows] == list(expected)
    for r in rows:
        assert not r["error"], r["error"]
        want = expected[r["id"]]
        for k, v in want.items():
            assert r[k] == v or (v != v and r[k] != r[k]), (r["id"], k, r[k], v)


def test_external_scheduler(cluster, runner, fmu_path, quick_matrix, tmp_path):
    cases = quick_matrix.cases
    table = execution.sweep(
        cluster.client, cases, fmu_path, str(tmp_path), batch_size=2, progress=False
    )
    same(table, local_rows(runner, cases))
    # Both workers took part, and each loaded the FMU once and reused its instance for all its
    # cases (fmi2Reset between runs).
    assert set(table.column("worker_pid").to_pylist()) == cluster.worker_pids()
    assert set(table.column("fmu_loads").to_pylist()) == {1}
    assert min(table.column("runs").to_pylist()) >= 4


def test_kill_worker_mid_sweep(cluster, runner, fmu_path, quick_matrix, tmp_path):
    cases = cases_of(quick_matrix)
    victim = cluster.workers[0]

    def kill(n_done, rows):
        # Once the victim has delivered a batch, with most of the sweep still to run.
        if victim.pid in {r["worker_pid"] for r in rows} and victim.poll() is None:
            os.kill(victim.pid, signal.SIGKILL)

    table = execution.sweep(
        cluster.client, cases, fmu_path, str(tmp_path), batch_size=2, progress=False,
        on_batch=kill,
    )  # fmt: skip
    assert victim.wait(timeout=10) == -signal.SIGKILL
    # The victim had done part of the sweep; the survivor did the rest, the victim's lost task
    # included.
    pids = table.column("worker_pid").to_pylist()
    assert victim.pid in pids and cluster.workers[1].pid in pids
    ids = table.column("id").to_pylist()
    assert len(ids) == len(set(ids)) == len(cases)
    same(table, local_rows(runner, cases))
    # The parts on disk hold every case once, too.
    assert sorted(execution.done_ids(os.path.join(tmp_path, "parts"))) == sorted(ids)


def test_resume(cluster, runner, fmu_path, quick_matrix, tmp_path):
    cases = quick_matrix.cases
    out = str(tmp_path)
    execution.sweep(
        cluster.client, cases, fmu_path, out, batch_size=3, progress=False, max_batches=2
    )
    first = execution.done_ids(os.path.join(out, "parts"))
    assert len(first) == 6
    ran = []

    def count(n, rows):
        ran.append(n)

    table = execution.sweep(
        cluster.client, cases, fmu_path, out, batch_size=3, progress=False, on_batch=count
    )
    assert len(ran) == 2  # only the two missing batches ran
    assert table.num_rows == len(cases)
    same(table, local_rows(runner, cases))


@pytest.mark.no_memcheck
def test_progress_line():
    import io

    buf = io.StringIO()
    p = execution.Progress("x", 10, stream=buf, every=0.0)
    p.update(5)
    assert "5/10 cases" in buf.getvalue() and "cases/s" in buf.getvalue()
    assert "ETA" in buf.getvalue()
