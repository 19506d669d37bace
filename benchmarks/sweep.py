"""Runs per hour of a sweep on this machine: -j 1, -j 2 and a two-worker Dask cluster, on the same runs.

The runs are the first K of missions/sweeps/offices.yaml (generated offices, truth pose, 320x240: the
file's own settings), and every backend runs all K through scenarios/suite.py as `sk8o test` does, each
into its own temporary folder (so each generates its worlds and writes its files itself). -j 1 runs
in this process; -j 2 in two spawned worker processes; the cluster is a local scheduler and two
single-thread workers (scenarios/local_cluster.py), so its figure is what the cluster path costs
over plain processes: pickling, the scheduler, the files coming back as bytes. Its start-up is timed
apart and left out of its runs/h, since a cluster is started once and then serves many suites.
Wall time is the suite's, first run started to last result in; runs/h = runs / wall. On 2 cores the
most two at a time can gain is 2x, less what else the machine is doing.
Run: python3 benchmarks/sweep.py [--runs K]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

# The script's own folder goes off the path: its distributed.py (a benchmark) would shadow Dask's `distributed`.
HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != HERE]
sys.path.insert(0, str(HERE.parent))

from scenarios.local_cluster import LocalDaskCluster  # noqa: E402
from scenarios.model import RunSpec  # noqa: E402
from scenarios.results import RunResult  # noqa: E402
from scenarios.suite import load_suite, run_suite  # noqa: E402

SWEEP = Path(__file__).resolve().parents[1] / "missions" / "sweeps" / "offices.yaml"


@dataclass
class Row:
    backend: str
    results: list[RunResult]
    wall_s: float

    @property
    def passed(self) -> int:
        return sum(r.passed for r in self.results)

    @property
    def runs_per_h(self) -> float:
        return len(self.results) / self.wall_s * 3600 if self.wall_s > 0 else 0.0

    @property
    def mean_run_s(self) -> float:
        return sum(r.wall_s for r in self.results) / len(self.results) if self.results else 0.0


def _progress(backend: str, total: int):
    done = 0
    started = time.perf_counter()

    def show(r: RunResult) -> None:
        nonlocal done
        done += 1
        first = (r.failures or [""])[0][:70]
        print(f"  {backend:<8} {done}/{total} at {time.perf_counter() - started:5.0f} s  {r.run_id}: {r.outcome} "
              f"({r.wall_s:.1f} s{', ' + first if first else ''})", flush=True)

    return show


def _timed(backend: str, specs: list[RunSpec], out: Path, jobs: int = 1, cluster: str | None = None) -> Row:
    print(f"{backend}: {len(specs)} run(s)", flush=True)
    t0 = time.perf_counter()
    results = run_suite(specs, out, jobs=jobs, cluster=cluster, on_result=_progress(backend, len(specs)))
    return Row(backend, results, time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=4, metavar="K", help="the first K runs of the sweep (default 4)")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be >= 1")
    specs = load_suite([SWEEP]).specs[:args.runs]
    load_before = os.getloadavg()[0]
    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="sk8o-sweep-") as tmp:
        out = Path(tmp)
        rows.append(_timed("j1", specs, out / "j1", jobs=1))
        rows.append(_timed("j2", specs, out / "j2", jobs=2))
        print("cluster: starting a scheduler and 2 workers", flush=True)
        with LocalDaskCluster(2, out / "dask") as cluster:
            print(f"cluster: up at {cluster.address} in {cluster.start_s:.1f} s", flush=True)
            rows.append(_timed("cluster", specs, out / "cluster", cluster=cluster.address))
        startup_s = cluster.start_s

    j1 = rows[0].runs_per_h
    print(f"\n{'backend':<9} {'runs':>4} {'passed':>6} {'wall s':>7} {'runs/h':>7} {'speed-up':>8} {'mean run s':>10}")
    for row in rows:
        print(f"{row.backend:<9} {len(row.results):>4} {row.passed:>6} {row.wall_s:>7.1f} {row.runs_per_h:>7.0f} "
              f"{row.runs_per_h / j1:>7.2f}x {row.mean_run_s:>10.1f}")
    print(f"cluster start-up (scheduler + 2 workers connected): {startup_s:.1f} s, not in its wall time")
    print(f"runs: {', '.join(s.run_id for s in specs)} at {specs[0].resolution[0]}x{specs[0].resolution[1]}, "
          f"pose {specs[0].pose_source}; speed-up is runs/h over j1's; mean run s is each run's own wall time")
    print(f"load average (1 min) {load_before:.1f} before, {os.getloadavg()[0]:.1f} after, on {os.cpu_count()} cores: "
          "other work takes from the second core that -j 2 and the cluster count on")
    j2, cl = rows[1].runs_per_h, rows[2].runs_per_h
    passed, total = sum(r.passed for r in rows), sum(len(r.results) for r in rows)
    print(f"sweep j1 {j1:.0f} runs/h | j2 {j2:.0f} runs/h ({j2 / j1:.2f}x) | cluster {cl:.0f} runs/h "
          f"({cl / j1:.2f}x) | start-up {startup_s:.1f} s | passed {passed}/{total}")


if __name__ == "__main__":
    main()
