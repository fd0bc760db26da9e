"""The README's cluster recipe, by hand: `dask scheduler` and `dask worker`
started as separate processes from the installed package (no PYTHONPATH,
outside the checkout), and `eha-campaign --scheduler` against them.

A batch that fails outside the model (here: workers whose `eha` binary is
missing) is recorded as "failed", the command exits non-zero with the
reason on its last line, and the same command run again, on healthy
workers, runs those batches and ends with every run a result."""
import os
import signal
import socket
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from conftest import ROOT

BIN = os.path.dirname(sys.executable)
CI16 = os.path.join(ROOT, "scenarios", "campaigns", "ci_16.toml")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "EHA_ROOT", "EHA_BIN", "EHA_FMU_DIR")}
    env.update(extra)
    return env


class Cluster:
    """A scheduler and its workers, each a process of its own, stopped at the end."""

    def __init__(self, cwd):
        self.cwd, self.port, self.procs, self.workers = str(cwd), _free_port(), [], []
        self.address = f"tcp://127.0.0.1:{self.port}"
        self._start([os.path.join(BIN, "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(self.port),
                     "--no-dashboard"], _clean_env())
        self._wait(lambda: self._connectable(), "the scheduler to listen")

    def _start(self, cmd, env):
        p = subprocess.Popen(cmd, cwd=self.cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def _connectable(self):
        try:
            socket.create_connection(("127.0.0.1", self.port), timeout=0.5).close()
            return True
        except OSError:
            return False

    def _wait(self, cond, what, timeout=60):
        t0 = time.monotonic()
        while not cond():
            if time.monotonic() - t0 > timeout:
                raise TimeoutError(f"waited {timeout} s for {what}")
            time.sleep(0.2)

    def n_workers(self):
        from dask.distributed import Client
        with Client(self.address, timeout=10) as c:
            return len(c.scheduler_info()["workers"])

    def add_workers(self, n, **env):
        for _ in range(n):
            self.workers.append(self._start([os.path.join(BIN, "dask"), "worker", self.address, "--nthreads", "1",
                                             "--no-dashboard"], _clean_env(**env)))
        want = len(self.workers)
        self._wait(lambda: self.n_workers() == want, f"{want} workers")

    def stop_workers(self):
        for p in self.workers:
            os.killpg(p.pid, signal.SIGTERM)
            p.wait(timeout=30)
            self.procs.remove(p)
        self.workers = []
        self._wait(lambda: self.n_workers() == 0, "the workers to leave")

    def close(self):
        for p in self.procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
                p.wait(timeout=30)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                os.killpg(p.pid, signal.SIGKILL)


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    yield c
    c.close()


def _campaign(cluster, out):
    # from outside the checkout, with nothing on PYTHONPATH: the installed package alone
    return subprocess.run([os.path.join(BIN, "eha-campaign"), CI16, "--scheduler", cluster.address,
                           "--out", str(out), "--no-progress"], cwd=cluster.cwd, env=_clean_env(),
                          capture_output=True, text=True, timeout=300)


def test_readme_recipe_runs_and_retries_failed_batches(cluster, tmp_path):
    out = tmp_path / "out"
    # Workers that cannot run the model: their eha binary is missing.
    cluster.add_workers(2, EHA_BIN=str(tmp_path / "no-such-eha"))
    r = _campaign(cluster, out)
    assert r.returncode == 3, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("error: 16 of 16 runs failed outside the model") and "no-such-eha" in last, last
    t = pq.read_table(out / "results.parquet").to_pandas()
    assert len(t) == 16 and set(t.status) == {"failed"}

    # Healthy workers: the same command runs the failed batches, not "0 batches run".
    cluster.stop_workers()
    cluster.add_workers(2)
    r = _campaign(cluster, out)
    assert r.returncode == 0, r.stderr
    assert "0 batches run" not in r.stderr
    t = pq.read_table(out / "results.parquet").to_pandas()
    assert len(t) == 16 and set(t.status) == {"ok"} and sorted(t.run_id) == list(range(16))

    # A fresh run on the same cluster gives the same numbers: the retried rows are results, not leftovers.
    r2 = _campaign(cluster, tmp_path / "fresh")
    assert r2.returncode == 0, r2.stderr
    u = pq.read_table(tmp_path / "fresh" / "results.parquet").to_pandas()
    assert (t.sort_values("run_id").tracking_max_pos.to_numpy() == u.sort_values("run_id").tracking_max_pos.to_numpy()).all()

    # Nothing left to do: a third run executes no batch.
    r3 = _campaign(cluster, out)
    assert r3.returncode == 0 and "0 batches run, " in r3.stderr, r3.stderr
