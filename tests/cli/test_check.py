"""`sk8o check`: the product's safety and contact audit of recordings, with an exit status for CI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import McapRecordingWriter
from sk8o.cli import main

MS = 1_000_000
REPO = Path(__file__).resolve().parents[2]


class Run:
    """A hand-written recording: each message at its own stamp, in order."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.writer = McapRecordingWriter(path)
        self.seq = 0

    def put(self, topic: str, msg, t_ms: int) -> None:
        msg.timestamp.FromNanoseconds(t_ms * MS)
        self.seq += 1
        self.writer.write(topic, msg.SerializeToString(), t_ms * MS, t_ms * MS, self.seq)

    def tracking(self, state: int, t_ms: int) -> None:
        self.put("slam/tracking", m.TrackingStatus(state=state), t_ms)

    def pose(self, t_ms: int) -> None:
        self.put("slam/pose", m.SlamPose(frame_id="map"), t_ms)

    def motors(self, speed: float, t_ms: int) -> None:
        self.put("cmd/motors", m.MotorCommand(speed_mps=speed, mode=m.MotorCommand.AUTO), t_ms)

    def truth(self, t_ms: int, in_collision: bool = False) -> None:
        truth = m.SimTruth(in_collision=in_collision, contact_obstacle="desk" if in_collision else "")
        truth.robot_map.x_m = 1.5
        self.put("sim/truth", truth, t_ms)

    def done(self) -> Path:
        self.writer.finish()
        return self.path


def drive_on_sight(run: Run, until_ms: int = 1000) -> None:
    run.tracking(m.TrackingStatus.OK, 0)
    for t in range(0, until_ms, 67):
        run.pose(t)
        run.truth(t)
        run.motors(0.2, t + 5)


def sk8o(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_a_recording_that_keeps_the_rules_passes(tmp_path, capsys):
    run = Run(tmp_path / "ok.mcap")
    drive_on_sight(run)
    code, out, _ = sk8o(["check", str(run.done())], capsys)
    assert code == 0, out
    assert out.startswith("PASS") and "15 motor commands, none breaks a rule" in out and "contact  none" in out


def test_driving_on_after_tracking_is_lost_fails_and_names_the_command(tmp_path, capsys):
    run = Run(tmp_path / "lost.mcap")
    drive_on_sight(run)
    run.tracking(m.TrackingStatus.LOST, 1000)
    run.motors(0.2, 1010)  # forward while blind: never allowed
    code, out, _ = sk8o(["check", str(run.done())], capsys)
    assert code == 1
    assert out.startswith("FAIL") and "1 of 16 motor commands break a rule" in out
    assert "t=1.01: moving while tracking is lost (no wheel odometry)" in out


def test_a_contact_in_the_simulators_truth_fails_even_when_every_command_is_legal(tmp_path, capsys):
    run = Run(tmp_path / "contact.mcap")
    drive_on_sight(run)
    run.truth(1000, in_collision=True)
    code, out, _ = sk8o(["check", str(run.done())], capsys)
    assert code == 1
    assert "1 contact(s) with obstacles" in out and "at 1.00 s, contact with desk, robot at x 1.50" in out


def test_a_robot_recording_without_truth_says_contact_is_unknown_and_one_without_commands_fails(tmp_path, capsys):
    robot = Run(tmp_path / "robot.mcap")
    robot.tracking(m.TrackingStatus.OK, 0)
    robot.pose(0)
    robot.motors(0.1, 5)
    empty = Run(tmp_path / "status_only.mcap")
    empty.put("executive/status", m.MissionStatus(state=m.MissionStatus.RUNNING), 0)
    code, out, _ = sk8o(["check", str(robot.done()), str(empty.done())], capsys)
    assert code == 1, "a recording with nothing to judge does not pass"
    assert "contact  not known: no sim/truth" in out
    assert "nothing to judge: the recording has no cmd/motors messages" in out
    assert out.rstrip().endswith("1 of 2 recordings passed")


def test_json_lists_every_report_with_its_verdict(tmp_path, capsys):
    run = Run(tmp_path / "ok.mcap")
    drive_on_sight(run, until_ms=500)
    code, out, _ = sk8o(["check", "--json", str(run.done())], capsys)
    assert code == 0
    (report,) = json.loads(out)
    assert report["passed"] is True and report["motor_commands"] == 8 and report["simulated"] is True


def test_a_missing_recording_is_one_line_and_status_2_before_any_audit(tmp_path, capsys):
    run = Run(tmp_path / "ok.mcap")
    drive_on_sight(run)
    code, out, err = sk8o(["check", str(run.done()), str(tmp_path / "missing.mcap")], capsys)
    assert code == 2 and out == ""
    assert err.strip() == f"sk8o check: {tmp_path / 'missing.mcap'}: no such recording"


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    from bus.config import BusConfig
    from sim.scenario import ScenarioConfig, run_scenario

    path = tmp_path_factory.mktemp("check") / "sim.mcap"
    summary, runner = run_scenario(ScenarioConfig(
        str(REPO / "missions" / "reach_goal.yaml"), ("mapping_duration_s=1.5",), width=160, height=120,
        pose_source="truth", record=str(path), max_sim_s=8.0, bus=BusConfig.isolated(listen="tcp/127.0.0.1:0"),
        publish=False))
    runner.close()
    return path, summary


def test_a_simulated_run_agrees_with_the_sims_own_live_audit(simulated, capsys):
    path, summary = simulated
    code, out, _ = sk8o(["check", str(path)], capsys)
    assert summary.safety_violations == [] and summary.contacts == 0
    assert code == 0 and "safety   ok" in out and "contact  none" in out
