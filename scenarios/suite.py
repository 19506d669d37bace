"""A suite: scenario files found, loaded, expanded into runs, run here or on a cluster, written up.

This is `sk8o test` without its command line, and what the project's own tests call. Runs go to
worker processes (`jobs`, spawned: each run opens its own Zenoh session and a fork would share the
parent's), or to a Dask cluster (scenarios/cluster.py); either way a run is `execute_run` and its
result comes back as data. The ids of the runs that did not pass are kept in OUT/last-failed.json for
`--rerun-failed`.
"""

from __future__ import annotations

import json
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

from executive.mission.errors import MissionError
from scenarios.execute import execute_run
from scenarios.expand import RunOptions, expand
from scenarios.loader import ScenarioErrors, find_scenario_files, load_scenario
from scenarios.model import RunSpec
from scenarios.results import ERROR, PASSED, RunResult

LAST_FAILED = "last-failed.json"


class SuiteError(ValueError):
    """The suite cannot start: no scenario files, files with errors, nothing to rerun."""

    def __init__(self, message: str, errors: Sequence[MissionError] = ()) -> None:
        self.errors = list(errors)
        super().__init__(message)


@dataclass
class Suite:
    specs: list[RunSpec]
    files: list[Path] = field(default_factory=list)


def load_suite(paths: Sequence[str | Path], options: RunOptions | None = None) -> Suite:
    """Every run of the scenario files named or found in the folders; all files' errors at once."""
    files = find_scenario_files(paths)
    missing = [str(p) for p in files if not p.exists()]
    if missing:
        raise SuiteError(f"no such file or folder: {', '.join(missing)}")
    if not files:
        raise SuiteError(f"no scenario files in {', '.join(str(p) for p in paths)} "
                         "(a scenario file is YAML with a top-level 'scenario:' key)")
    errors: list[MissionError] = []
    specs: list[RunSpec] = []
    for file in files:
        try:
            specs.extend(expand(load_scenario(file), options))
        except ScenarioErrors as exc:
            errors.extend(exc.errors)
    if errors:
        raise SuiteError(f"{len(errors)} error(s) in the scenario files", errors)
    seen: dict[str, str] = {}
    for spec in specs:
        if spec.run_id in seen:
            raise SuiteError(f"two scenarios are both named '{spec.scenario}' ({seen[spec.run_id]} and {spec.file}); "
                             "names must be unique in a suite")
        seen[spec.run_id] = spec.file
    return Suite(specs, files)


def only_failed(specs: list[RunSpec], out_dir: Path) -> list[RunSpec]:
    """The runs that did not pass last time in out_dir (SuiteError when there is no record of it)."""
    path = out_dir / LAST_FAILED
    try:
        failed = set(json.loads(path.read_text(encoding="utf-8"))["failed"])
    except FileNotFoundError:
        raise SuiteError(f"nothing to rerun: {path} does not exist (run the suite once first)") from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise SuiteError(f"cannot read {path}: {exc}") from None
    return [spec for spec in specs if spec.run_id in failed]


def run_suite(specs: Sequence[RunSpec], out_dir: Path, jobs: int = 1, cluster: str | None = None,
              on_start: Callable[[str], None] | None = None,
              on_result: Callable[[RunResult], None] | None = None) -> list[RunResult]:
    """Run every spec; results in the specs' order. jobs=1 runs in this process (no start-up cost)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if cluster:
        from scenarios.cluster import run_on_cluster

        results = run_on_cluster(cluster, list(specs), out_dir, execute_run, on_result, on_start=on_start)
    elif jobs <= 1:
        results = []
        for spec in specs:
            if on_start:
                on_start(spec.run_id)
            result = _guarded(spec, out_dir)
            results.append(result)
            if on_result:
                on_result(result)
    else:
        results = _in_processes(specs, out_dir, jobs, on_start, on_result)
    _remember(results, out_dir)
    return results


def _guarded(spec: RunSpec, out_dir: Path) -> RunResult:
    """execute_run, with anything unforeseen turned into an ERROR result rather than a dead suite."""
    try:
        return execute_run(spec, out_dir)
    except Exception as exc:  # noqa: BLE001 - one broken run must not take the others down
        return RunResult(spec.run_id, spec.scenario, spec.file, dict(spec.variation), ERROR,
                         [f"the run crashed: {type(exc).__name__}: {exc}"])


def _in_processes(specs: Sequence[RunSpec], out_dir: Path, jobs: int, on_start: Callable[[str], None] | None,
                  on_result: Callable[[RunResult], None] | None) -> list[RunResult]:
    by_id: dict[str, RunResult] = {}
    queue = list(specs)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        running: dict[Future[RunResult], RunSpec] = {}
        while queue or running:
            while queue and len(running) < jobs:  # submit only what can start: the table's "running" is true
                spec = queue.pop(0)
                running[pool.submit(_guarded, spec, out_dir)] = spec
                if on_start:
                    on_start(spec.run_id)
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                spec = running.pop(future)
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a worker that died (killed, out of memory)
                    result = RunResult(spec.run_id, spec.scenario, spec.file, dict(spec.variation), ERROR,
                                       [f"the worker process died: {type(exc).__name__}: {exc}"])
                by_id[spec.run_id] = result
                if on_result:
                    on_result(result)
    return [by_id[spec.run_id] for spec in specs]


def _remember(results: list[RunResult], out_dir: Path) -> None:
    failed = [r.run_id for r in results if r.outcome != PASSED]
    (out_dir / LAST_FAILED).write_text(json.dumps({"failed": failed}, indent=1) + "\n", encoding="utf-8")
