"""Decision-debugging speed: rerun (x real time) on a thesis-like mission, inspect on 10 minutes.

Recordings are synthesised by driving the executive on scripted inputs (debug.synthetic) and written
in live order, camera frames included (reduced resolution, so the files stay a reasonable size).
Baselines measured side by side: reading and decoding every message of the recording (what a
non-selective tool pays), and the recording's own real-time span.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from common.recording import read_messages  # noqa: E402
from debug.inspect import TIMELINE_TOPICS, inspect_recording, tree_at  # noqa: E402
from debug.rerun import rerun_recording  # noqa: E402
from debug.synthetic import Interval, ScriptedScenario, record_scripted_mission  # noqa: E402

MISSION = REPO / "missions" / "reach_goal.yaml"
# A mission that keeps driving for the whole ten minutes: back and forth between two corners.
PATROL = """
mission:
  name: patrol
  description: Map, then drive back and forth between two corners of the room until stopped.
parameters:
  max_speed_mps: {type: float, default: 0.25, min: 0.0, max: 0.25}
subtrees:
  drive_to_goal:
    description: plan, replan (held while rates are excessive) and follow the carrot to the goal
    tree:
      guard:
        condition: stop_on_tracking_loss
        child:
          sequence:
            - plan
            - parallel:
                policy: success_on_one
                children:
                  - while: {condition: pause_on_excessive_rate, child: {replan: {period_s: 1.5}}}
                  - sequence:
                      - follow_carrot: {max_speed_mps: $max_speed_mps}
                      - goal_reached
tree:
  sequence:
    - initialise_floor_plane
    - map_while_stationary: {duration_s: 7.5}
    - repeat:
        child:
          sequence:
            - set_goal: {goal: [1.0, 5.5]}
            - drive_to_goal
            - set_goal: {goal: [0.0, 0.0]}
            - drive_to_goal
"""
RERUN_GOAL_X = 200.0
# The rerun speed this benchmark measured before the rerun path was sped up (decompressing only the
# chunk records it needs, snapshots from a template): the old path cannot run side by side any more.
# Measured on the 2-core shared development machine, best of three runs of this benchmark.
RERUN_BEFORE_X = 44.0
INSPECT_GOAL_S = 2.0


def decode_everything(path: Path) -> float:
    """Baseline: every message read and decoded (camera frames too)."""
    started = time.perf_counter()
    for r in read_messages(path):
        if r.message_encoding == "protobuf":
            r.decode()
    return time.perf_counter() - started


def stock_reader_inspect(path: Path) -> float:
    """Baseline: the timeline topics read with the mcap package's StreamReader and decoded."""
    started = time.perf_counter()
    for r in read_messages(path, TIMELINE_TOPICS):
        r.decode()
    return time.perf_counter() - started


def best_of(n: int, fn):
    best, value = float("inf"), None
    for _ in range(n):
        started = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - started)
    return best, value


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="sk8o-replay-bench-") as tmp:
        measure(Path(tmp))


def measure(tmp: Path) -> None:
    # Thesis scenario: 7.5 s stationary mapping, drive to the goal, the camera covered for 1.5 s.
    thesis = tmp / "thesis.mcap"
    t0 = time.perf_counter()
    run = record_scripted_mission(thesis, ScriptedScenario(
        str(MISSION), ["goal={x: 1.0, y: 5.5}"], max_duration_s=120.0, camera_covered=Interval(15.0, 16.5),
        pitch_spike=Interval(12.0, 12.4), camera_size=(320, 240)))
    synth_s = time.perf_counter() - t0
    rerun_s, report = best_of(3, lambda: rerun_recording(thesis))
    assert report.identical, "rerun of an unchanged mission must be identical"
    speed_x = report.recorded_span_s / rerun_s
    decode_s = decode_everything(thesis)

    # Ten minutes of patrolling, camera at 160x120.
    patrol = tmp / "patrol.yaml"
    patrol.write_text(PATROL)
    long = tmp / "ten_minutes.mcap"
    t0 = time.perf_counter()
    long_run = record_scripted_mission(long, ScriptedScenario(
        str(patrol), [], max_duration_s=600.0,
        camera_covered=Interval(300.0, 301.5), pitch_spike=Interval(200.0, 200.4), camera_size=(160, 120)))
    long_synth_s = time.perf_counter() - t0
    inspect_s, ins = best_of(3, lambda: inspect_recording(long))
    at_s, tree = best_of(3, lambda: tree_at(long, 300.8))
    long_decode_s = decode_everything(long)
    stock_s = stock_reader_inspect(long)

    size_mb = thesis.stat().st_size / 1e6
    long_mb = long.stat().st_size / 1e6
    print(f"{'measure':<44} {'value':>12}  notes")
    print(f"{'thesis recording':<44} {run.duration_s:>10.1f} s  {run.ticks} ticks, {size_mb:.0f} MB, "
          f"camera 320x240, made in {synth_s:.1f} s, result {run.final_state}")
    print(f"{'rerun wall time (read + tick + compare)':<44} {rerun_s:>10.3f} s  {report.ticks} ticks, identical")
    print(f"{'rerun speed':<44} {speed_x:>10.1f} x  real time (goal >= {RERUN_GOAL_X:.0f}; "
          f"{RERUN_BEFORE_X:.0f}x measured before the speed-up)")
    print(f"{'baseline: decode every message (thesis)':<44} {decode_s:>10.3f} s")
    print(f"{'ten-minute recording':<44} {long_run.duration_s:>10.1f} s  {long_run.ticks} ticks, {long_mb:.0f} MB, "
          f"camera 160x120, made in {long_synth_s:.1f} s")
    print(f"{'inspect (summary + timeline)':<44} {inspect_s:>10.3f} s  {len(ins.events)} events")
    print(f"{'inspect --at 300.8 s':<44} {at_s:>10.3f} s  tick {tree.tick}")
    print(f"{'baseline: decode every message (10 min)':<44} {long_decode_s:>10.3f} s  "
          f"{long_decode_s / inspect_s:.1f}x the selective inspect")
    print(f"{'baseline: timeline topics via StreamReader':<44} {stock_s:>10.3f} s  "
          f"{stock_s / inspect_s:.1f}x the selective inspect (reading only, no timeline)")
    print(f"rerun {speed_x:.0f}x real time (goal >= {RERUN_GOAL_X:.0f}, was {RERUN_BEFORE_X:.0f}x before the "
          f"speed-up) | inspect 10 min {inspect_s:.2f} s "
          f"(goal < {INSPECT_GOAL_S:.0f}) | inspect --at {at_s:.2f} s | {stock_s / inspect_s:.1f}x StreamReader")


if __name__ == "__main__":
    main()
