"""Every scenario with the full stack (SLAM pose) at 640x480, then the stack's speed run alone.

Prints, per scenario: result, whether that is what the scenario expects, mission time, minimum clearance
(beyond the footprint), contacts, safety violations and the speed in x real time. The scenarios run two
at a time (this machine has 2 cores; each run is one process: render, SLAM, mapping, executive, arbiter,
dynamics), so their speed column is under load; the thesis scenario then runs alone at 640x480 and at
320x240 for the speed figures of the last line.
Run: python3 benchmarks/missions.py [--only NAME ...] [-j N]
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bus import BusConfig  # noqa: E402
from sim.scenario import CameraCover, CameraCoverNear, ScenarioConfig, run_scenario  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "missions" / "scenarios"
# Scenarios whose right outcome is a clean failure, and the words the reason must contain.
EXPECT_FAILURE = {"unreachable": "no path", "closed_pen": "no path"}
# camera_covered: the lens covered for 2 s mid-drive; wall_facing: for 12 s (longer than the tracking guard
# waits) as the robot enters the plain alcove, so recovery must back up on odometry.
COVERS = {"camera_covered": (CameraCover(15.0, 2.0),), "wall_facing": (CameraCoverNear(4.9, 0.0, 0.3, 12.0),)}


def run(name: str, width: int = 640, height: int = 480):
    cfg = ScenarioConfig(str(SCENARIOS / f"{name}.yaml"), width=width, height=height, pose_source="slam",
                         covers=COVERS.get(name, ()), max_sim_s=240.0, publish=False,
                         bus=BusConfig(multicast_scouting=False, gossip_scouting=False))
    summary, _ = run_scenario(cfg)
    return name, summary


def as_expected(name: str, s) -> bool:
    if s.contacts or s.safety_violations:
        return False
    if name in EXPECT_FAILURE:
        return s.result == "failed" and EXPECT_FAILURE[name] in s.reason
    return s.success


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="*", help="scenario names (default: all)")
    parser.add_argument("-j", "--jobs", type=int, default=2, help="scenarios run at once (default 2)")
    args = parser.parse_args()
    names = args.only or sorted(p.stem for p in SCENARIOS.glob("*.yaml"))
    t0 = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for name, s in pool.map(run, names):
            ok = as_expected(name, s)
            rows.append((name, s, ok))
            print(f"  {name}: {s.result} ({s.reason[:90]})", flush=True)
    _, alone = run("thesis_lab")
    _, fast = run("thesis_lab", 320, 240)
    print(f"\n{'scenario':<16} {'result':<10} {'as expected':<11} {'time s':>7} {'clear m':>8} "
          f"{'contact':>7} {'unsafe':>6} {'x real':>7}")
    for name, s, ok in rows:
        print(f"{name:<16} {s.result:<10} {'yes' if ok else 'NO':<11} {s.sim_time_s:>7.1f} "
              f"{s.min_clearance_m:>8.2f} {s.contacts:>7} {len(s.safety_violations):>6} {s.speed_x_realtime:>7.2f}")
    print(f"(scenarios {args.jobs} at a time; {time.perf_counter() - t0:.0f} s in all)")
    expected = sum(1 for r in rows if r[2])
    contacts = sum(r[1].contacts for r in rows)
    clearance = min(r[1].min_clearance_m for r in rows)
    unsafe = sum(len(r[1].safety_violations) for r in rows)
    print(f"missions {expected}/{len(rows)} as expected (goal all) | contacts {contacts} (goal 0) | "
          f"min clearance {clearance:.2f} m (goal >= 0.05) | unsafe commands {unsafe} (goal 0) | "
          f"640x480 alone {alone.speed_x_realtime:.2f}x real time (goal >= 1) | "
          f"320x240 {fast.speed_x_realtime:.2f}x (goal >= 3)")


if __name__ == "__main__":
    main()
