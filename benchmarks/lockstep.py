"""The whole lockstep stack (`sk8o sim`, SLAM pose, recording on) in x real time, one core and two.

The thesis mission (missions/reach_goal.yaml, lab) runs at 640x480 and at 320x240, first with
``threads=1`` (everything on the calling thread: the baseline) and then with the default two (ORB
levels, the depth image and map integration beside the serial render -> SLAM -> executive chain).
Both runs record as `sk8o sim` does; the benchmark then checks that the two-core run decided exactly
what the one-core run decided (every motor command, SLAM pose, tracking status, grid, plan and tree
state, byte for byte) and that `sk8o rerun` of its recording says "identical".

    python3 benchmarks/lockstep.py [--mission missions/reach_goal.yaml] [--resolutions 640x480,320x240]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from common.recording import read_messages  # noqa: E402
from debug.rerun import rerun_recording  # noqa: E402
from sim.scenario import ScenarioConfig, run_scenario  # noqa: E402

GOALS_X = {"640x480": 2.5, "320x240": 6.0}
# What the run decided and saw; stamps are sim time, so these are byte-identical between equal runs.
# (perception/status and diagnostics carry wall-clock timings and are left out.)
DECISION_TOPICS = ("cmd/motors", "cmd/auto", "slam/pose", "slam/tracking", "map/grid", "plan/path", "executive/status",
                   "executive/tree", "perception/floor", "robot/state", "sim/truth")


def _run(mission: str, resolution: str, threads: int, record: Path) -> float:
    width, height = (int(v) for v in resolution.split("x"))
    cfg = ScenarioConfig(mission=mission, width=width, height=height, pose_source="slam", record=str(record),
                         record_camera_every=15, threads=threads)
    summary, _ = run_scenario(cfg)
    if not summary.success:
        raise SystemExit(f"{mission} at {resolution} with {threads} thread(s) did not succeed: {summary.reason}")
    return summary.speed_x_realtime


def _decisions(record: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.data) for m in read_messages(record, topics=DECISION_TOPICS)]


def _first_difference(a: list, b: list) -> str:
    for k, (x, y) in enumerate(zip(a, b, strict=False)):
        if x != y:
            return f"message {k}: {x[0]} at {x[1] / 1e9:.3f} s vs {y[0]} at {y[1] / 1e9:.3f} s"
    return f"{len(a)} vs {len(b)} messages"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mission", default=str(REPO / "missions" / "reach_goal.yaml"))
    parser.add_argument("--resolutions", default="640x480,320x240")
    args = parser.parse_args()
    resolutions = [r for r in args.resolutions.split(",") if r]
    rows = []
    with tempfile.TemporaryDirectory(prefix="sk8o-lockstep-") as tmp:
        for resolution in resolutions:
            speeds, records = {}, {}
            for threads in (1, 2):
                records[threads] = Path(tmp) / f"{resolution}-{threads}.mcap"
                speeds[threads] = _run(args.mission, resolution, threads, records[threads])
                print(f"{resolution} {threads} thread(s): {speeds[threads]:.2f}x real time", flush=True)
            one, two = _decisions(records[1]), _decisions(records[2])
            same = one == two
            rerun = rerun_recording(records[2])
            rows.append((resolution, speeds[1], speeds[2], len(two), same, rerun.identical))
            if not same:
                print(f"  decisions differ: {_first_difference(one, two)}")
    print()
    header = f"{'resolution':<10} {'1 thread':>9} {'2 threads':>10} {'gain':>6} {'goal':>6}  {'messages':>8}  " \
             f"{'same as 1 thread':>16}  {'rerun':>9}"
    print(header)
    print("-" * len(header))
    for resolution, one_x, two_x, count, same, identical in rows:
        goal = GOALS_X.get(resolution)
        print(f"{resolution:<10} {one_x:>8.2f}x {two_x:>9.2f}x {two_x / one_x:>5.2f}x "
              f"{(f'{goal:.1f}x' if goal else '-'):>6}  {count:>8}  {('yes' if same else 'NO'):>16}  "
              f"{('identical' if identical else 'DIVERGES'):>9}")
    parts = [f"{r} {two_x:.2f}x real time (goal >= {GOALS_X.get(r, float('nan')):.1f}; 1 thread {one_x:.2f}x)"
             for r, one_x, two_x, *_ in rows]
    unchanged = all(same and identical for *_, same, identical in rows)
    print("lockstep " + " | ".join(parts) + f" | decisions unchanged: {'yes' if unchanged else 'NO'}")
    return 0 if unchanged else 1


if __name__ == "__main__":
    raise SystemExit(main())
