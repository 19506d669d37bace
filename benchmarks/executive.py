"""Tick cost of the executive on reach_goal.yaml, snapshot publishing included.

Runs the thesis mission in lockstep simulation (ground-truth pose, 320x240, so the run is short) and
times, for every tick, the executive's tick plus publishing its results (path, perception requests,
cmd/auto, executive/tree, status) on a real Zenoh session.
Run: python3 benchmarks/executive.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bus import BusConfig  # noqa: E402
from sim.scenario import ScenarioConfig, ScenarioRunner  # noqa: E402

MISSION = Path(__file__).resolve().parents[1] / "missions" / "reach_goal.yaml"


def main() -> None:
    runner = ScenarioRunner(ScenarioConfig(str(MISSION), width=320, height=240, pose_source="truth",
                                           bus=BusConfig(multicast_scouting=False, gossip_scouting=False)))
    tick_ms: list[float] = []
    publish_ms: list[float] = []
    tick, publish = runner.executive.tick, runner.exec_out.publish

    def timed_tick(snapshot):
        t0 = time.perf_counter()
        result = tick(snapshot)
        tick_ms.append((time.perf_counter() - t0) * 1e3)
        return result

    def timed_publish(result, heard=None):
        t0 = time.perf_counter()
        publish(result, heard)
        publish_ms.append((time.perf_counter() - t0) * 1e3)

    runner.executive.tick = timed_tick
    runner.exec_out.publish = timed_publish
    try:
        summary = runner.run()
    finally:
        runner.close()
    t = np.array(tick_ms)
    p = np.array(publish_ms)
    total = t + p
    print(f"mission {summary.mission}: {summary.result} after {len(t)} ticks ({summary.sim_time_s:.1f} s sim)")
    print(f"{'part':<22} {'mean ms':>8} {'p50 ms':>8} {'p99 ms':>8} {'max ms':>8}")
    for name, a in (("tick", t), ("publish results", p), ("tick + publish", total)):
        print(f"{name:<22} {a.mean():>8.3f} {np.percentile(a, 50):>8.3f} {np.percentile(a, 99):>8.3f} {a.max():>8.3f}")
    print(f"executive tick+publish mean {total.mean():.2f} ms (goal < 1) | p99 {np.percentile(total, 99):.2f} ms "
          f"(goal < 3) | budget 66.7 ms at 15 Hz")


if __name__ == "__main__":
    main()
