"""Every scenario with the full stack (SLAM pose) at 640x480, and the thesis scenario at 320x240.

Prints, per scenario: result, mission time, minimum clearance, contacts, safety violations and the
simulation speed in x real time (the whole stack: render, SLAM, mapping, executive, arbiter, dynamics,
in one process on this machine).
Run: python3 benchmarks/missions.py [--only NAME ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bus import BusConfig  # noqa: E402
from sim.scenario import CameraCover, ScenarioConfig, run_scenario  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "missions" / "scenarios"
EXPECT_FAILURE = {"unreachable"}
COVERS = {"camera_covered": (CameraCover(15.0, 2.0),)}


def run(name: str, width: int, height: int):
    cfg = ScenarioConfig(str(SCENARIOS / f"{name}.yaml"), width=width, height=height, pose_source="slam",
                         covers=COVERS.get(name, ()), max_sim_s=240.0, publish=False,
                         bus=BusConfig(multicast_scouting=False, gossip_scouting=False))
    summary, _ = run_scenario(cfg)
    return summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--only", nargs="*", help="scenario names (default: all)")
    args = parser.parse_args()
    names = args.only or sorted(p.stem for p in SCENARIOS.glob("*.yaml"))
    rows = []
    for name in names:
        s = run(name, 640, 480)
        ok = (not s.success and s.result == "failed") if name in EXPECT_FAILURE else s.success
        rows.append((name, "640x480", s, ok))
        print(f"  {name}: {s.result} ({s.reason[:70]})", flush=True)
    fast = run("thesis_lab", 320, 240)
    rows.append(("thesis_lab", "320x240", fast, fast.success))
    print(f"{'scenario':<16} {'res':<8} {'result':<10} {'as expected':<11} {'time s':>7} {'clear m':>8} "
          f"{'cont':>5} {'unsafe':>6} {'x real':>7}")
    for name, res, s, ok in rows:
        print(f"{name:<16} {res:<8} {s.result:<10} {'yes' if ok else 'NO':<11} {s.sim_time_s:>7.1f} "
              f"{s.min_clearance_m:>8.2f} {s.contacts:>5} {len(s.safety_violations):>6} {s.speed_x_realtime:>7.2f}")
    full = [r for r in rows if r[1] == "640x480"]
    expected = sum(1 for r in full if r[3])
    contacts = sum(r[2].contacts for r in rows)
    slowest = min(r[2].speed_x_realtime for r in full)
    print(f"missions {expected}/{len(full)} as expected (goal all) | contacts {contacts} (goal 0) | "
          f"640x480 slowest {slowest:.2f}x real time (goal >= 1) | 320x240 {fast.speed_x_realtime:.2f}x (goal >= 3)")


if __name__ == "__main__":
    main()
