"""Two cores may only make a lockstep run faster: with ``threads=2`` (ORB levels, depth and mapping
beside the serial chain) every decision and everything it was based on must be byte-identical to the
one-thread run."""

from __future__ import annotations

from pathlib import Path

from bus.config import BusConfig
from common.recording import read_messages
from sim.scenario import ScenarioConfig, run_scenario

REPO = Path(__file__).resolve().parents[2]
TOPICS = ("cmd/motors", "cmd/auto", "slam/pose", "slam/tracking", "map/grid", "plan/path", "executive/status",
          "executive/tree", "perception/floor")


def _record(path: Path, threads: int) -> list[tuple[str, int, bytes]]:
    # Long enough to fit the floor, map while stationary, plan and start driving on the SLAM pose.
    summary, _ = run_scenario(ScenarioConfig(
        str(REPO / "missions" / "reach_goal.yaml"), width=320, height=240, pose_source="slam",
        record=str(path), max_sim_s=12.0, threads=threads, bus=BusConfig.isolated(listen="tcp/127.0.0.1:0"),
        publish=False))
    assert summary.sim_time_s >= 11.9
    return [(m.topic, m.log_time_ns, m.data) for m in read_messages(path, topics=TOPICS)]


def test_two_threads_decide_exactly_what_one_thread_decides(tmp_path):
    one = _record(tmp_path / "one.mcap", threads=1)
    two = _record(tmp_path / "two.mcap", threads=2)
    topics = {topic for topic, _, _ in one}
    assert {"cmd/motors", "slam/pose", "map/grid", "plan/path"} <= topics  # it planned and drove
    assert any(topic == "cmd/motors" and data for topic, _, data in one)
    assert two == one
