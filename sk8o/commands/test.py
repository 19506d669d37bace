"""`sk8o test PATH...`: run scenario files (and folders of them) as a test suite, with reports for CI."""

from __future__ import annotations

import argparse
import os
import sys
import time
from contextlib import ExitStack
from pathlib import Path

from sk8o.busargs import positive_int, positive_seconds
from sk8o.commands.sim import _resolution

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "test", help="run scenario files as a test suite (parallel, JUnit, HTML report, cluster)",
        description="Run the scenario files named, and those found in the folders named (YAML files with a "
        "top-level 'scenario:' key). Each scenario is a mission in a world with events during the run "
        "(objects appearing, people walking, nodes killed, topics dropped, the lens covered, operator "
        "commands), expectations (result, reason, time limits, clearance, replans, tracking-lost and paused "
        "time, distance to goal, topics and messages) and variations (seeds, parameter grids, worlds, "
        "generated worlds), expanded into runs. Every run is a lockstep simulation of the whole stack, "
        "recorded, drawn and audited as `sk8o check` audits; contact with anything fails it. "
        "Exit status: 0 every run passed, 1 some run failed, 2 the scenario files have errors or nothing "
        "could be run.",
        epilog="Examples: sk8o test missions/scenarios -j 2 --junit out.xml --report out/ ; "
        "sk8o test missions/sweeps/offices.yaml --cluster tcp://10.0.0.5:8786 (or --cluster local:2 to try that "
        "path here) ; sk8o test missions/scenarios --rerun-failed. The scenario format: "
        "docs/scenarios.md (editors: scenarios/scenario.schema.json).")
    p.add_argument("paths", nargs="+", metavar="PATH", help="scenario files or folders")
    p.add_argument("-j", "--jobs", type=positive_int, default=os.cpu_count() or 1, metavar="N",
                   help="runs at once, each in its own process (default: the number of cores, here "
                   f"{os.cpu_count() or 1}); 1 runs in this process")
    p.add_argument("--out", type=Path, default=Path("runs/test"), metavar="DIR",
                   help="where recordings, pictures and generated worlds go (default runs/test)")
    p.add_argument("--junit", type=Path, default=None, metavar="FILE", help="write JUnit XML for CI")
    p.add_argument("--report", type=Path, default=None, metavar="DIR",
                   help="write an HTML report (DIR/index.html): every run's summary, picture and failed "
                   "expectations, and each scenario's success rate with a 95 %% interval")
    p.add_argument("--rerun-failed", action="store_true",
                   help="run only the runs that did not pass in the last run into --out")
    p.add_argument("-k", dest="select", default=None, metavar="TEXT",
                   help="run only the runs whose id contains TEXT")
    p.add_argument("--cluster", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (pip install 'sk8o[cluster]'); "
                   "recordings and pictures come back into --out. local:N starts a Dask scheduler and N "
                   "single-thread workers on this machine for this command (logs in --out/dask) and runs there: "
                   "the cluster path without a second machine")
    p.add_argument("--resolution", type=_resolution, default=None, metavar="WxH",
                   help="camera resolution for every run (default: each scenario's, else 640x480)")
    p.add_argument("--pose-source", choices=["slam", "truth"], default=None,
                   help="pose source for every run (default: each scenario's, else slam)")
    p.add_argument("--max-time", type=positive_seconds, default=None, metavar="S",
                   help="sim time limit for every run (default: each scenario's, else 300 s)")
    p.add_argument("--list", action="store_true", help="list the runs the files expand to, and stop")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from scenarios.expand import RunOptions
    from scenarios.suite import SuiteError, load_suite, only_failed, run_suite
    from scenarios.table import LiveTable

    local_workers = _local_workers(args.cluster)
    if local_workers == 0:
        print(f"sk8o test: --cluster {args.cluster}: local:N needs a whole number of workers N >= 1, "
              "e.g. local:2", file=sys.stderr)
        return 2
    options = RunOptions(resolution=args.resolution, pose_source=args.pose_source, max_sim_s=args.max_time)
    try:
        suite = load_suite(args.paths, options)
        specs = suite.specs
        if args.rerun_failed:
            specs = only_failed(specs, args.out)
    except SuiteError as exc:
        for error in exc.errors:
            print(error, file=sys.stderr)
        print(f"sk8o test: {exc}", file=sys.stderr)
        return 2
    if args.select:
        specs = [s for s in specs if args.select in s.run_id]
    if not specs:
        print("sk8o test: no runs to do" + (" (none failed last time)" if args.rerun_failed else
                                            f" (-k {args.select} matches none)"), file=sys.stderr)
        return 0 if args.rerun_failed else 2
    if args.list:
        for spec in specs:
            print(f"{spec.run_id}  ({spec.file})")
        print(f"{len(specs)} run(s) from {len(suite.files)} file(s)")
        return 0
    unwritable = _unwritable(args)
    if unwritable:  # before anything runs: a suite's results must not be lost at the end
        print(f"sk8o test: {unwritable}", file=sys.stderr)
        return 2
    if local_workers:
        where = f"a local Dask cluster of {local_workers} worker(s)"
    else:
        where = f"the cluster at {args.cluster}" if args.cluster else f"{min(args.jobs, len(specs))} process(es)"
    print(f"sk8o test: {len(specs)} run(s) from {len(suite.files)} file(s) on {where}; files in {args.out}/",
          file=sys.stderr)
    table: LiveTable | None = None
    started = time.perf_counter()
    try:
        with ExitStack() as stack:
            cluster = args.cluster
            if local_workers:
                from scenarios.local_cluster import LocalDaskCluster

                local = stack.enter_context(LocalDaskCluster(local_workers, args.out / "dask"))
                cluster = local.address
                print(f"sk8o test: local Dask cluster at {cluster}, {local_workers} worker(s), up in "
                      f"{local.start_s:.1f} s", file=sys.stderr)
            table = LiveTable(len(specs))
            results = run_suite(specs, args.out, jobs=args.jobs, cluster=cluster, on_start=table.started,
                                on_result=table.finished)
    except KeyboardInterrupt:
        if table:
            print(table.close(), file=sys.stderr)
        return 130
    except _cluster_errors() as exc:
        if table:
            print(table.close(), file=sys.stderr)
        print(f"sk8o test: {exc}", file=sys.stderr)
        return 2
    print(table.close(), file=sys.stderr)
    elapsed = time.perf_counter() - started
    try:
        if args.junit:
            from scenarios.junit import write_junit

            write_junit(results, args.junit, total_wall_s=elapsed)
            print(f"JUnit XML: {args.junit}", file=sys.stderr)
        if args.report:
            from scenarios.report import write_report

            print(f"report: {write_report(results, args.report, total_wall_s=elapsed)}", file=sys.stderr)
    except OSError as exc:  # the recordings and pictures are in --out whatever happens here
        print(f"sk8o test: cannot write {exc.filename or 'the reports'}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    return 0 if all(r.passed for r in results) else 1


def _unwritable(args: argparse.Namespace) -> str | None:
    """What of --out, --report and --junit cannot be written ("" when all can), checked by making the folders."""
    folders = [("--out", args.out)] + ([("--report", args.report)] if args.report else []) + \
        ([("--junit", args.junit.parent)] if args.junit else [])
    for option, folder in folders:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            return f"{option} {folder}: cannot make the folder: {exc.strerror or exc}"
        if not os.access(folder, os.W_OK):
            return f"{option} {folder}: the folder is not writable"
    if args.junit and args.junit.is_dir():
        return f"--junit {args.junit} is a folder; name a file, e.g. {args.junit / 'junit.xml'}"
    return None


def _local_workers(address: str | None) -> int | None:
    """N of a ``local:N`` address (0 when N is not a whole number >= 1); None for any other address."""
    if address is None or not address.startswith("local:"):
        return None
    n = address.removeprefix("local:")
    return int(n) if n.isascii() and n.isdigit() else 0


def _cluster_errors() -> tuple[type[BaseException], ...]:
    from scenarios.cluster import ClusterError  # also raised when `distributed` is not installed

    return (ClusterError,)
