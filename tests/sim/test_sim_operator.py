"""`sk8o sim` obeys operator commands like `sk8o run`: a ScenarioRunner publishing on an isolated bus,
commanded by a real operator session (in this process, and `sk8o mission` as another process).

The runner paces itself to the wall clock (``realtime``, as `sk8o sim --realtime`) on a world-less
mission that would wait for ten minutes, at the smallest camera resolution; the operator waits on the
runner's statuses, never on sleeps.
"""

from __future__ import annotations

import subprocess
import sys
import threading
import uuid
from pathlib import Path

import pytest

from bus import Bus, BusConfig, Node
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import read_messages
from sim.scenario import ScenarioConfig, ScenarioRunner
from tests.conftest import python_env

S = m.MissionStatus
C = m.OperatorCommand
MISSION = "mission:\n  name: hold\n  description: stand and wait\ntree:\n  wait: {duration_s: 600.0}\n"


class Operator:
    """An operator session on the runner's bus: statuses seen, commands sent with a request id."""

    def __init__(self, endpoint: str) -> None:
        self.bus = Bus(BusConfig.isolated(connect=endpoint))
        self.node = Node("operator", self.bus)
        self.statuses: list[m.MissionStatus] = []
        self.cond = threading.Condition()
        self.node.subscribe("executive/status", self._add)
        self.pub = self.node.publisher("executive/command")

    def _add(self, received) -> None:
        with self.cond:
            self.statuses.append(received.msg)
            self.cond.notify_all()

    def wait(self, pred, timeout_s: float = 20.0) -> m.MissionStatus:
        with self.cond:
            assert self.cond.wait_for(lambda: any(pred(s) for s in self.statuses), timeout_s), \
                [(S.State.Name(s.state), s.command_id) for s in self.statuses[-5:]]
            return next(s for s in self.statuses if pred(s))

    def send(self, action: int, reason: str = "") -> tuple[m.OperatorCommand, int, m.MissionStatus]:
        """Send a command; wait for its verdict. Returns (message, sequence number, verdict status)."""
        assert wait_for_match(self.pub, 20.0), "the runner never subscribed to executive/command"
        cmd = C(action=action, reason=reason, sender="test operator", request_id=uuid.uuid4().hex)
        stamp = self.node.clock.now_ns()  # the operator's wall clock, not the runner's sim clock
        cmd.timestamp.FromNanoseconds(stamp)
        seq = self.pub.publish(cmd, stamp)
        return cmd, seq, self.wait(lambda s: s.command_id == cmd.request_id)

    def close(self) -> None:
        self.node.close()
        self.bus.close()


@pytest.fixture
def runner(tmp_path, endpoint):
    """A realtime ScenarioRunner recording to tmp_path, running in a thread: (runner, result box, thread)."""
    mission = tmp_path / "hold.yaml"
    mission.write_text(MISSION)
    cfg = ScenarioConfig(str(mission), world="empty", width=64, height=48, pose_source="truth",
                         record=str(tmp_path / "run.mcap"), max_sim_s=120.0, realtime=True,
                         bus=BusConfig.isolated(listen=endpoint))
    r = ScenarioRunner(cfg)
    box: dict = {}
    th = threading.Thread(target=lambda: box.setdefault("summary", r.run()), daemon=True)
    th.start()
    yield r, box, th
    if th.is_alive():  # a failed test: end the run, then close
        r.executive.state = S.ABORTED
        th.join(10)
    r.close()


def test_a_runner_on_the_bus_obeys_pause_resume_and_abort_and_records_them(runner, endpoint):
    r, box, th = runner
    op = Operator(endpoint)
    try:
        op.wait(lambda s: s.state == S.RUNNING)
        pause, pause_seq, verdict = op.send(C.PAUSE, "look")
        assert verdict.command_accepted and verdict.command_reply == "paused"
        assert verdict.state == S.PAUSED and "look" in verdict.reason
        resume, resume_seq, verdict = op.send(C.RESUME)
        assert verdict.command_accepted and verdict.state == S.RUNNING
        abort, abort_seq, verdict = op.send(C.ABORT, "done")
        assert verdict.command_accepted and verdict.state == S.ABORTED
        th.join(20)
        assert not th.is_alive(), "an aborted mission ends the run"
    finally:
        op.close()
    summary = box["summary"]
    assert summary.result == "aborted" and "done" in summary.reason
    r.close()
    recorded = list(read_messages(r.cfg.record, topics=["executive/command"]))
    sent = ((pause, pause_seq), (resume, resume_seq), (abort, abort_seq))
    assert [(x.decode(), x.seq, x.publish_time_ns) for x in recorded] == [
        (cmd, seq, cmd.timestamp.ToNanoseconds()) for cmd, seq in sent]
    # Each command is an input of the tick that applied it, as in `sk8o run` (what `sk8o rerun` reads).
    refs = [(i.topic, i.seq) for x in read_messages(r.cfg.record, topics=["executive/tree"])
            for i in x.decode().inputs if i.topic == "executive/command"]
    assert refs == [("executive/command", seq) for _, seq in sent]


def test_sk8o_mission_pause_and_abort_reach_a_realtime_sim(runner, endpoint):
    r, box, th = runner
    watch = Operator(endpoint)
    try:
        watch.wait(lambda s: s.state == S.RUNNING)
        for action, state in (("pause", S.PAUSED), ("abort", S.ABORTED)):
            proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "mission", action, "--connect", endpoint,
                                   "--no-scouting", "--timeout", "20"],
                                  env=python_env(), capture_output=True, text=True, timeout=60)
            assert proc.returncode == 0, proc.stdout + proc.stderr
            assert proc.stdout.startswith({"pause": "paused", "abort": "aborted"}[action])
            assert r.executive.state == state
        th.join(20)
        assert not th.is_alive()
    finally:
        watch.close()
    assert box["summary"].result == "aborted"
    assert Path(r.cfg.record).exists()


def test_lockstep_runs_on_the_bus_stay_identical_when_no_command_arrives(tmp_path):
    """Publishing (and so listening for commands) changes nothing in a lockstep run without commands."""
    from bus.config import free_tcp_endpoint

    mission = tmp_path / "short.yaml"
    mission.write_text(MISSION.replace("600.0", "1.0"))
    runs = []
    for i in range(2):
        cfg = ScenarioConfig(str(mission), world="empty", width=64, height=48, pose_source="truth",
                             record=str(tmp_path / f"run{i}.mcap"), max_sim_s=5.0,
                             bus=BusConfig.isolated(listen=free_tcp_endpoint()))
        r = ScenarioRunner(cfg)
        try:
            assert r.run().result == "succeeded"
        finally:
            r.close()
        runs.append([(x.topic, x.data, x.log_time_ns, x.publish_time_ns, x.seq)
                     for x in read_messages(cfg.record)])
    assert runs[0] == runs[1]
    assert not any(topic == "executive/command" for topic, *_ in runs[0])
