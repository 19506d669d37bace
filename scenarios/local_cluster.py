"""A real Dask cluster on this machine: a scheduler and N single-thread worker processes on loopback.

It is the cluster path of `sk8o test --cluster local:N`, the project's cluster tests and the sweep
benchmark: the same scheduler, workers, pickling and file transfer as a cluster of hosts, so trying
that path needs no second machine. Each worker has one thread because a run is one CPU-bound
simulation; N workers are N runs at once.

    with LocalDaskCluster(2) as cluster:
        results = run_on_cluster(cluster.address, specs, out_dir, execute_run)

The processes are started with this interpreter, this process's environment and working directory,
and the project importable (workers unpickle the run function by reference); their output goes to
``folder``. Start-up waits on the scheduler file and the scheduler's own worker count, never on a
fixed time; a cluster that does not come up is a LocalClusterError (a ClusterError, so `sk8o test`
reports it as it reports an unreachable cluster) carrying the tails of its logs. On exit the workers
stop first (a worker that outlives its scheduler waits to reconnect instead of leaving), then the
scheduler: terminated, killed if they do not go within the timeout.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from scenarios.cluster import ClusterError, _connect, _distributed

START_TIMEOUT_S = 60.0  # generous: a loaded 2-core machine can take many seconds to import Dask twice
STOP_TIMEOUT_S = 10.0
LOG_TAIL_CHARS = 2000
POLL_S = 0.02  # between looks at the scheduler file; the wait itself ends on the file, not on a time


class LocalClusterError(ClusterError):
    """The local cluster did not come up; the message ends with the tails of its processes' logs."""


def project_root() -> Path:
    """The folder holding this copy of the project's packages (the checkout, or site-packages)."""
    return Path(__file__).resolve().parents[1]


def worker_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: this process's environment) with this copy of the project importable, and
    Dask's sampling profiler off unless ``base`` says otherwise.

    An installed package (in site-packages) imports anywhere already; a source checkout goes first
    on PYTHONPATH, so the workers run the same code as this process even if another copy is installed.
    """
    env = dict(os.environ if base is None else base)
    # Dask samples every worker thread's stack each 10 ms for its dashboard's profile: under the GIL that
    # takes from a CPU-bound run (benchmarks/sweep.py), and nobody reads the profile of a scenario run.
    env.setdefault("DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED", "False")
    root = project_root()
    installed = {Path(p).resolve() for p in [*site.getsitepackages(), site.getusersitepackages()]}
    if root not in installed:
        env["PYTHONPATH"] = os.pathsep.join(p for p in [str(root), env.get("PYTHONPATH", "")] if p)
    return env


class LocalDaskCluster:
    """A scheduler and ``n_workers`` single-thread workers, up between ``__enter__`` and ``__exit__``.

    ``folder`` holds the scheduler file, one log per process and Dask's scratch space (default: a
    temporary folder, removed on exit but kept when start-up fails, for its logs). ``env`` replaces
    the processes' environment (default: this process's, see worker_env). ``n_workers=0`` is a
    scheduler alone: a cluster that cannot take runs.
    """

    def __init__(self, n_workers: int, folder: Path | None = None, env: Mapping[str, str] | None = None,
                 start_timeout_s: float = START_TIMEOUT_S, stop_timeout_s: float = STOP_TIMEOUT_S) -> None:
        if n_workers < 0:
            raise ValueError(f"n_workers must be >= 0, not {n_workers}")
        self.n_workers = n_workers
        self._given_folder = folder
        self.folder = Path(folder) if folder is not None else Path()
        self.env = dict(env) if env is not None else None
        self.start_timeout_s = start_timeout_s
        self.stop_timeout_s = stop_timeout_s
        self.address = ""
        self.workers: list[str] = []  # the workers' addresses, once they are all connected
        self.start_s = 0.0  # how long start-up took
        self._scheduler: subprocess.Popen[bytes] | None = None
        self._workers: list[subprocess.Popen[bytes]] = []

    @property
    def scheduler_file(self) -> Path:
        return self.folder / "scheduler.json"

    def __enter__(self) -> LocalDaskCluster:
        _distributed()  # a ClusterError now rather than N processes failing to import it
        started = time.monotonic()
        if self._given_folder is None:
            self.folder = Path(tempfile.mkdtemp(prefix="sk8o-dask-"))
        self.folder.mkdir(parents=True, exist_ok=True)
        self.scheduler_file.unlink(missing_ok=True)  # a stale file would send the workers to a dead address
        try:
            self._scheduler = self._start("scheduler", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                          "--port", "0", "--no-dashboard", "--scheduler-file", str(self.scheduler_file))
            # Started together: the workers wait for the scheduler file themselves, so imports overlap.
            for n in range(1, self.n_workers + 1):
                self._workers.append(self._start(
                    f"worker{n}", "distributed.cli.dask_worker", "--nworkers", "1", "--nthreads", "1", "--no-nanny",
                    "--no-dashboard", "--host", "127.0.0.1", "--scheduler-file", str(self.scheduler_file)))
            deadline = started + self.start_timeout_s
            self.address = self._scheduler_address(deadline)
            self.workers = self._wait_for_workers(deadline)
        except BaseException as exc:
            self.close(keep_folder=isinstance(exc, LocalClusterError))  # the message points at the logs
            raise
        self.start_s = time.monotonic() - started
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def close(self, keep_folder: bool = False) -> None:
        """Stop the workers, then the scheduler (by their process ids); remove a temporary folder."""
        for group in (self._workers, [self._scheduler] if self._scheduler else []):
            for proc in group:
                if proc.poll() is None:
                    proc.terminate()
            for proc in group:
                try:
                    proc.wait(timeout=self.stop_timeout_s)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout=self.stop_timeout_s)
        self._workers, self._scheduler = [], None
        if self._given_folder is None and self.folder != Path() and not keep_folder:
            shutil.rmtree(self.folder, ignore_errors=True)

    def logs(self) -> str:
        """The tail of every process's log, for a message that says why the cluster did not come up."""
        return "\n".join(f"--- {p.name}\n{p.read_text(errors='replace')[-LOG_TAIL_CHARS:]}"
                         for p in sorted(self.folder.glob("*.log")))

    def _start(self, name: str, module: str, *args: str) -> subprocess.Popen[bytes]:
        env = {**(self.env if self.env is not None else worker_env()),
               "DASK_TEMPORARY_DIRECTORY": str(self.folder)}  # scratch space and its locks stay in the folder
        with open(self.folder / f"{name}.log", "wb") as log:
            # A session of its own: Ctrl-C in the terminal reaches this process, which stops them in order.
            return subprocess.Popen([sys.executable, "-m", module, *args], env=env, stdout=log,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)

    def _failed(self, what: str) -> LocalClusterError:
        return LocalClusterError(f"the local Dask cluster did not start: {what} (logs in {self.folder})\n{self.logs()}")

    def _scheduler_address(self, deadline: float) -> str:
        """The address the scheduler wrote to its file, polled for until the scheduler exits or time runs out."""
        assert self._scheduler is not None
        while True:
            try:
                return str(json.loads(self.scheduler_file.read_text(encoding="utf-8"))["address"])
            except (OSError, ValueError, KeyError):
                pass  # not written yet, or half written
            if self._scheduler.poll() is not None:
                raise self._failed(f"the scheduler exited with status {self._scheduler.returncode}")
            if time.monotonic() > deadline:
                raise self._failed(f"the scheduler wrote no address in {self.start_timeout_s:g} s")
            time.sleep(POLL_S)

    def _wait_for_workers(self, deadline: float) -> list[str]:
        """The workers' addresses once all have connected; a worker that exits ends the wait at once."""
        try:
            with _connect(self.address, max(1.0, deadline - time.monotonic())) as client:
                return self._connected_workers(client, deadline)
        except LocalClusterError:
            raise
        except ClusterError as exc:  # the scheduler wrote its address but does not answer there
            raise self._failed(str(exc)) from exc

    def _connected_workers(self, client: Any, deadline: float) -> list[str]:
        while True:
            try:
                if self.n_workers:  # Dask takes no 0 here; a scheduler alone is up once it answers
                    client.wait_for_workers(self.n_workers, timeout=min(1.0, max(0.1, deadline - time.monotonic())))
                return sorted(client.nthreads())
            except TimeoutError:
                pass
            dead = [n for n, p in enumerate(self._workers, 1) if p.poll() is not None]
            if dead:
                raise self._failed(f"worker{dead[0]} exited with status {self._workers[dead[0] - 1].returncode}")
            if time.monotonic() > deadline:
                have = len(client.nthreads())
                raise self._failed(f"{have} of {self.n_workers} workers connected in {self.start_timeout_s:g} s")
