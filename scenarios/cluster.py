"""Scenario runs on an existing Dask distributed cluster: one task per run, its files brought back as bytes.

Why Dask distributed rather than Ray: it is pure-Python wheels on top of tornado and msgpack (no
native runtime, no object-store daemon, nothing GPU-shaped), a cluster is two commands on any
machine that has the project installed (``dask scheduler``; ``dask worker ADDRESS`` per host), and
what a run needs is exactly its core: "call this function over there, give me its return value,
tell me when it is done". Runs are independent and coarse (seconds to minutes each), so nothing
else (actors, a task graph, shared memory) is worth a heavier install.

    results = run_on_cluster("tcp://10.0.0.5:8786", specs, out_dir, execute, on_result=table.add)

``execute(spec, tmpdir) -> RunResult`` runs on a worker, so it and the specs travel by pickle: it
must be a module-level function the workers can import (the project installed there, or on their
PYTHONPATH). Each task runs in a fresh temporary directory on the worker; the recording and the
picture it names come back as bytes and are written into ``out_dir`` on this machine, so the
returned results point at local files. A task that raises, or a worker that dies under it, becomes
an ERROR result; only an unreachable scheduler (or a cluster without workers) is a ClusterError.
"""

from __future__ import annotations

import gc
import tempfile
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType
from typing import Any

from scenarios.results import ERROR, RunResult

FILE_FIELDS = ("recording", "picture")  # the RunResult fields naming files that travel back with it


class ClusterError(RuntimeError):
    """The cluster cannot take runs: its scheduler is unreachable, it has no workers, Dask is missing."""


def _one_line(exc: BaseException) -> str:
    """``ValueError: its first line``: what a table cell or a JUnit message can hold."""
    lines = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {lines[0]}" if lines else type(exc).__name__


def _distributed() -> ModuleType:
    """Dask distributed, imported on first use: it is an optional extra (``pip install 'sk8o[cluster]'``)."""
    try:
        import distributed
    except ImportError as exc:
        raise ClusterError(f"Dask distributed is not installed (pip install 'sk8o[cluster]'): {exc}") from exc
    return distributed


@contextmanager
def _connect(address: str, timeout_s: float) -> Iterator[Any]:
    """A distributed.Client for ``address``, closed afterwards; ClusterError when it cannot connect."""
    distributed = _distributed()
    problem = ""
    try:
        client = distributed.Client(address, timeout=timeout_s, set_as_default=False)
    except Exception as exc:  # refused, timed out, a malformed address: all mean "not reachable"
        problem = _one_line(exc)
    if problem:
        # A half-made Client sits in a reference cycle; left to the interpreter's exit, its __del__ waits
        # 4 s for an event loop that has stopped. Collected now, while the loop runs, it closes at once.
        gc.collect()
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: {problem}")
    try:
        yield client
    finally:
        client.close()


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def describe_cluster(address: str, timeout_s: float = 10.0) -> str:
    """One status line: the scheduler's address, its workers and their threads."""
    with _connect(address, timeout_s) as client:
        nthreads = client.nthreads()
    return (f"Dask scheduler {address}: {_plural(len(nthreads), 'worker')}, "
            f"{_plural(sum(nthreads.values()), 'thread')}")


def _run_remote(execute: Callable[[Any, Path], RunResult], spec: Any) -> tuple[dict[str, Any], dict[str, bytes]]:
    """On the worker: one run in a fresh directory; its result as plain data and its files as bytes."""
    from distributed import get_worker

    with tempfile.TemporaryDirectory(prefix="sk8o-run-") as tmp:
        result = execute(spec, Path(tmp))
        files = {}
        for name in FILE_FIELDS:
            path = getattr(result, name)
            if path and Path(path).is_file():
                files[name] = Path(path).read_bytes()
        result.worker = get_worker().address
        return result.to_dict(), files


def _error_result(spec: Any, problem: BaseException | str) -> RunResult:
    """The ERROR result of a run whose task raised (or never ran); what the spec says of itself."""
    run_id = str(getattr(spec, "run_id", spec))
    variation = getattr(spec, "variation", {})
    return RunResult(run_id=run_id, scenario=str(getattr(spec, "scenario", run_id)),
                     file=str(getattr(spec, "file", "")),
                     variation=dict(variation) if isinstance(variation, dict) else {},
                     outcome=ERROR, failures=[problem if isinstance(problem, str) else _one_line(problem)])


class _LocalFiles:
    """Writes the files that came back into out_dir under their own names, made unique in this call."""

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.taken: set[str] = set()

    def write(self, remote_path: str, field: str, run_id: str, data: bytes) -> str:
        name = Path(remote_path).name
        if name in ("", ".", ".."):
            name = f"{run_id}.{field}"
        stem, suffix = Path(name).stem, Path(name).suffix
        candidate, n = name, 1
        while candidate in self.taken:
            n += 1
            candidate = f"{stem}-{n}{suffix}"
        self.taken.add(candidate)
        target = self.out_dir / candidate
        target.write_bytes(data)
        return str(target)


def _collect(future: Any, spec: Any, files: _LocalFiles) -> RunResult:
    """The finished task's result with its files written locally, or an ERROR result when it raised."""
    try:
        data, blobs = future.result()
        result = RunResult.from_dict(data)
    except Exception as exc:  # the run's own exception, a killed worker, a cancelled or unreadable task
        return _error_result(spec, exc)
    for name in FILE_FIELDS:
        remote = getattr(result, name)
        local = files.write(remote, name, result.run_id, blobs[name]) if remote and name in blobs else None
        setattr(result, name, local)
    return result


def _unsendable(execute: Callable[[Any, Path], RunResult], spec: Any) -> str:
    """Why the run cannot travel to a worker ("" when it can): checked here, Dask's own message names its graph."""
    import cloudpickle  # what Dask pickles tasks with; installed with it

    try:
        cloudpickle.dumps((execute, spec))
    except Exception as exc:
        return f"the run cannot be sent to the cluster: {_one_line(exc)}"
    return ""


def _key(spec: Any) -> str:
    """A task key that names the run on the Dask dashboard (unique: a suite may run twice)."""
    return f"sk8o-run-{getattr(spec, 'run_id', 'run')}-{uuid.uuid4().hex[:8]}"


def run_on_cluster(address: str, specs: Sequence[Any], out_dir: Path, execute: Callable[[Any, Path], RunResult],
                   on_result: Callable[[RunResult], None] | None = None, timeout_s: float = 30,
                   on_start: Callable[[str], None] | None = None) -> list[RunResult]:
    """Run every spec on the cluster at ``address``; the results in spec order, files local in ``out_dir``.

    ``on_result`` is called with each result as its run finishes (completion order), ``on_start`` with
    a run's id as it is sent. ``timeout_s`` bounds connecting and waiting for a first worker, not the runs.
    """
    distributed = _distributed()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results: list[RunResult | None] = [None] * len(specs)

    def done(index: int, result: RunResult) -> None:
        results[index] = result
        if on_result is not None:
            on_result(result)

    with _connect(address, timeout_s) as client:
        try:
            client.wait_for_workers(1, timeout=timeout_s)
        except Exception as exc:
            raise ClusterError(f"the Dask scheduler at {address} has no workers (waited {timeout_s:g} s): "
                               f"{_one_line(exc)}") from exc
        index_of: dict[str, int] = {}
        waiting = list(enumerate(specs))
        running = distributed.as_completed([], loop=client.loop)

        def submit_next() -> None:
            """Send the next run that can be sent (one that cannot is an ERROR result at once)."""
            while waiting:
                i, spec = waiting.pop(0)
                unsendable = _unsendable(execute, spec)
                if unsendable:
                    done(i, _error_result(spec, unsendable))
                    continue
                try:
                    future = client.submit(_run_remote, execute, spec, key=_key(spec), pure=False, retries=0)
                except Exception as exc:
                    done(i, _error_result(spec, exc))
                    continue
                index_of[future.key] = i
                running.add(future)
                if on_start is not None:
                    on_start(str(getattr(spec, "run_id", future.key)))
                return

        def top_up() -> None:
            """One run per worker thread (as many as there are now), the next as one finishes: runs differ
            in length several times over, and runs given to workers up front leave one busy while
            another idles."""
            threads = max(1, sum(client.nthreads().values()))
            while waiting and running.count() < threads:
                submit_next()

        top_up()
        files = _LocalFiles(out)
        for future in running:
            i = index_of[future.key]
            result = _collect(future, specs[i], files)
            future.release()  # the worker holds the files' bytes until the last reference goes
            done(i, result)
            top_up()
    missing = [i for i, r in enumerate(results) if r is None]
    if missing:  # as_completed yields every future; this would be a bug, not a failed run
        raise RuntimeError(f"no result for runs {missing}")
    return [r for r in results if r is not None]
