"""Decision debugging on recordings made by the simulator (sim.scenario, the engine of `sk8o sim`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from common.recording import read_messages
from debug.inspect import inspect_recording, tree_at
from debug.rerun import rerun_recording

REPO = Path(__file__).resolve().parents[2]


def simulate(path: Path, pose_source: str, width: int, height: int, covers=(), overrides=()) -> Path:
    from bus.config import BusConfig
    from sim.scenario import CameraCover, ScenarioConfig, run_scenario

    summary, runner = run_scenario(ScenarioConfig(
        str(REPO / "missions" / "reach_goal.yaml"), tuple(overrides), width=width, height=height,
        pose_source=pose_source, record=str(path), covers=tuple(CameraCover(*c) for c in covers),
        bus=BusConfig.isolated(listen="tcp/127.0.0.1:0"), publish=False))
    runner.close()
    return path


@pytest.fixture(scope="module")
def sim_truth_recording(tmp_path_factory) -> Path:
    """A complete reach_goal mission in the lab on ground-truth poses, at 160x120 (a few seconds)."""
    return simulate(tmp_path_factory.mktemp("sim") / "truth.mcap", "truth", 160, 120,
                    overrides=["mapping_duration_s=1.5"])


def test_rerun_of_a_simulated_mission_is_identical_for_every_tick(sim_truth_recording):
    report = rerun_recording(sim_truth_recording)
    ticks = sum(1 for _ in read_messages(sim_truth_recording, ["executive/tree"]))
    assert report.recorded_result == "SUCCEEDED"
    assert report.identical and report.ticks == ticks


def test_rerun_of_a_simulated_mission_at_lower_speed_reports_the_first_driving_tick(sim_truth_recording):
    report = rerun_recording(sim_truth_recording, overrides=["max_speed_mps=0.1"])
    trees = [r.decode() for r in read_messages(sim_truth_recording, ["executive/tree"])]
    first_driving = next(s.tick for s in trees if s.command.speed_mps > 0.0)
    assert report.first is not None and report.first.tick == first_driving
    assert any(d.what == "command" for d in report.first.differences)


def test_simulated_motor_board_reports_wheel_odometry_every_step_and_the_executive_sees_it(sim_truth_recording):
    truths = [r.decode() for r in read_messages(sim_truth_recording, ["sim/truth"])]
    states = [r.decode() for r in read_messages(sim_truth_recording, ["robot/state"])]
    assert [s.timestamp.ToNanoseconds() for s in states] == [t.timestamp.ToNanoseconds() for t in truths]
    assert all(s.odometry_valid and s.balancing and s.battery_v == pytest.approx(25.2) for s in states)
    driving = [(s.measured_speed_mps, t.speed_mps) for s, t in zip(states, truths, strict=True) if t.speed_mps > 0.2]
    assert driving and all(abs(meas - true) < 0.02 for meas, true in driving)
    trees = [r.decode() for r in read_messages(sim_truth_recording, ["executive/tree"])]
    assert all("robot/state" in {i.topic for i in snap.inputs} for snap in trees)
    seen = {i["topic"]: i for i in tree_at(sim_truth_recording, 15.0).inputs}
    assert seen["robot/state"]["value"].startswith("battery 25.2 V, balancing, wheels ")


@pytest.mark.slow
def test_inspect_at_a_covered_camera_in_simulation_shows_the_tracking_guard(tmp_path):
    path = simulate(tmp_path / "covered.mcap", "slam", 320, 240, covers=[(20.0, 2.0)])
    lost = next(e for e in inspect_recording(path).events if e.kind == "tracking" and "lost" in e.text)
    tree = tree_at(path, lost.t_s + 0.5)
    nodes = {n["name"]: n for n in tree.nodes}
    assert nodes["stop_on_tracking_loss"]["status"] == "RUNNING"
    assert "tracking lost" in nodes["stop_on_tracking_loss"]["feedback"]
    assert tree.command["speed_mps"] == 0.0 and tree.command["yaw_rate_rps"] == 0.0
    assert rerun_recording(path).identical
