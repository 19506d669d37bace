"""Every shipped scenario with the full stack (SLAM pose) at 640x480, then the stack's speed run alone.

The scenarios are missions/scenarios/*.yaml run as `sk8o test` runs them (scenarios/suite.py), but all
at the thesis' resolution on the SLAM pose; "as expected" is the scenario file's own verdict (its
`expect:`, zero contact, a clean safety audit). Prints per run: verdict, result, mission time, minimum
clearance (beyond the footprint), contacts, safety violations and the speed in x real time. The runs go
two at a time (2 cores; each is one process), so their speed column is under load; the thesis scenario
then runs alone at 640x480 and at 320x240 for the speed figures of the last line.
Run: python3 benchmarks/missions.py [--only NAME ...] [-j N]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from scenarios.expand import RunOptions  # noqa: E402
from scenarios.suite import load_suite, run_suite  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "missions" / "scenarios"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="*", help="scenario names (default: all)")
    parser.add_argument("-j", "--jobs", type=int, default=2, help="runs at once (default 2)")
    args = parser.parse_args()
    specs = load_suite([SCENARIOS], RunOptions(resolution=(640, 480), pose_source="slam")).specs
    if args.only:
        specs = [s for s in specs if s.scenario in args.only]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as out:
        def show(r):
            print(f"  {r.run_id}: {r.outcome} ({(r.failures or [r.summary.get('reason', '')])[0][:90]})", flush=True)

        rows = run_suite(specs, Path(out), jobs=max(1, args.jobs), on_result=show)
        thesis = load_suite([SCENARIOS / "thesis_lab.yaml"],
                            RunOptions(resolution=(640, 480), pose_source="slam")).specs
        (alone,) = run_suite(thesis, Path(out) / "alone")
        fast_spec = load_suite([SCENARIOS / "thesis_lab.yaml"], RunOptions(resolution=(320, 240), pose_source="slam"))
        (fast,) = run_suite(fast_spec.specs, Path(out) / "fast")
    print(f"\n{'run':<22} {'verdict':<8} {'result':<10} {'time s':>7} {'clear m':>8} "
          f"{'contact':>7} {'unsafe':>6} {'x real':>7}")
    for r in rows:
        s = r.summary
        unsafe_n = len(s.get("safety_violations", []))
        print(f"{r.run_id[:22]:<22} {r.outcome:<8} {s.get('result', '-'):<10} {s.get('sim_time_s') or 0:>7.1f} "
              f"{s.get('min_clearance_m') or 0:>8.2f} {s.get('contacts', 0):>7} {unsafe_n:>6} "
              f"{s.get('speed_x_realtime') or 0:>7.2f}")
    print(f"(runs {args.jobs} at a time; {time.perf_counter() - t0:.0f} s in all)")
    expected = sum(r.passed for r in rows)
    contacts = sum(r.summary.get("contacts", 0) for r in rows)
    clearance = min((r.summary.get("min_clearance_m") or 0.0) for r in rows) if rows else 0.0
    unsafe = sum(len(r.summary.get("safety_violations", [])) for r in rows)
    print(f"missions {expected}/{len(rows)} as expected (goal all) | contacts {contacts} (goal 0) | "
          f"min clearance {clearance:.2f} m (goal >= 0.05) | unsafe commands {unsafe} (goal 0) | "
          f"640x480 alone {alone.summary.get('speed_x_realtime', 0):.2f}x real time (goal >= 1) | "
          f"320x240 {fast.summary.get('speed_x_realtime', 0):.2f}x (goal >= 3)")


if __name__ == "__main__":
    main()
