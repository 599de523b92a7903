"""Fixtures of the workbench tests: a DropRunner on the built FMU, and a Dask scheduler with two
workers started as separate processes on 127.0.0.1."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from oleostrut.workbench import cases, drops


@pytest.fixture(scope="session")
def runner(fmu_path):
    r = drops.DropRunner(fmu_path)
    yield r
    r.close()


@pytest.fixture(scope="session")
def ssp_dir():
    """target/ssp with the landing packages (scripts/cosim.sh builds them)."""
    from oleostrut import paths

    if not os.path.isfile(os.path.join(paths.SSP_DIR, "landing-level.ssp")):
        pytest.fail("target/ssp is missing: run scripts/cosim.sh --test (or oleostrut ssp)")
    return paths.SSP_DIR


@pytest.fixture(scope="session")
def quick_matrix():
    return cases.load(cases.builtin("quick"))


class Cluster:
    """``dask scheduler`` and two ``dask worker --no-nanny`` processes (no nanny: killing a worker
    kills it, nothing restarts it)."""

    def __init__(self, tmp):
        self.dask = os.path.join(os.path.dirname(sys.executable), "dask")
        self.file = os.path.join(tmp, "scheduler.json")
        self.log = open(os.path.join(tmp, "cluster.log"), "w")  # noqa: SIM115
        self.scheduler = self._start(
            "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
            "--scheduler-file", self.file,
        )  # fmt: skip
        self._wait(lambda: os.path.isfile(self.file))
        self.workers = [
            self._start(
                "worker",
                "--scheduler-file",
                self.file,
                "--nthreads",
                "1",
                "--no-nanny",
                "--host",
                "127.0.0.1",
                "--no-dashboard",
                "--name",
                f"w{i}",
            )  # fmt: skip
            for i in range(2)
        ]
        from distributed import Client

        self.client = Client(scheduler_file=self.file, timeout="30s")
        self.client.wait_for_workers(2, timeout=60)

    def _start(self, *args):
        return subprocess.Popen([self.dask, *args], stdout=self.log, stderr=subprocess.STDOUT)

    @staticmethod
    def _wait(cond, timeout=60.0):
        t0 = time.monotonic()
        while not cond():
            if time.monotonic() - t0 > timeout:
                raise TimeoutError("the Dask scheduler did not start")
            time.sleep(0.1)

    def worker_pids(self):
        return {p.pid for p in self.workers}

    def close(self):
        self.client.close()
        for p in [*self.workers, self.scheduler]:
            if p.poll() is None:
                p.terminate()
        for p in [*self.workers, self.scheduler]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        self.log.close()


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(str(tmp_path))
    yield c
    c.close()
