"""`sk8o mission`: goals checked before sending, and the exit status is the executive's verdict.

The end-to-end tests start a real ExecutiveNode (15 Hz on the wall clock) on an isolated Zenoh session
and run `sk8o mission` as another process that connects to it.
"""

from __future__ import annotations

import subprocess
import sys
import threading

import pytest

from bus import Bus, BusConfig, Node
from bus.config import free_tcp_endpoint
from bus_schemas import sk8o_msgs_pb2 as m
from executive.mission import load_mission_text
from executive.node import ExecutiveNode
from sk8o.cli import main as sk8o
from tests.conftest import python_env

S = m.MissionStatus
LONG = "mission: {name: long}\ntree: {wait: {duration_s: 600.0}}\n"
SHORT = "mission: {name: short}\ntree: {log: {message: done}}\n"


def _mission(endpoint: str, *args: str, timeout: float = 20.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sk8o.cli", "mission", *args, "--connect", endpoint,
                           "--no-scouting", "--timeout", str(timeout)],
                          env=python_env(), capture_output=True, text=True, timeout=60)


class Statuses:
    """Every executive/status an observer on the bus saw, with a wait on a condition."""

    def __init__(self, node: Node) -> None:
        self.items: list[m.MissionStatus] = []
        self.cond = threading.Condition()
        node.subscribe("executive/status", self.add)

    def add(self, received) -> None:
        with self.cond:
            self.items.append(received.msg)
            self.cond.notify_all()

    def wait(self, pred, timeout_s: float = 20.0) -> m.MissionStatus:
        with self.cond:
            assert self.cond.wait_for(lambda: any(pred(s) for s in self.items), timeout_s), \
                [(S.State.Name(s.state), s.command_id) for s in self.items[-5:]]
            return next(s for s in self.items if pred(s))


@pytest.fixture
def live(bus, endpoint):
    """A factory: an ExecutiveNode ticking MISSION at 15 Hz on ``bus``, and an observer of its statuses."""
    started: list[Node] = []

    def start(text: str) -> tuple[ExecutiveNode, Statuses]:
        exe = ExecutiveNode(load_mission_text(text, "live.yaml"), bus=bus)
        watch = Node("observer", bus)
        started.extend((exe, watch))
        statuses = Statuses(watch)
        exe.start()
        return exe, statuses

    yield start
    for node in reversed(started):
        node.close()


# --- goals refused before sending -----------------------------------------------------------------

def test_goal_nan_exits_2_with_one_line_and_no_traceback():
    # A client with no router cannot open the bus: the refusal must come before any bus is opened.
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "mission", "goal", "nan", "0", "--mode", "client",
                           "--connect", free_tcp_endpoint(), "--no-scouting", "--timeout", "1"],
                          env=python_env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "x is not finite" in lines[0], proc.stderr
    assert proc.stdout == ""


@pytest.mark.parametrize("coords, word", [(["0", "inf"], "y is not finite"), (["1e308", "0"], "outside"),
                                          (["0", "-1001"], "outside")])
def test_absurd_goals_exit_2_before_sending(coords, word, capsys):
    code = sk8o(["mission", "goal", *coords, "--mode", "client", "--connect", free_tcp_endpoint(),
                 "--no-scouting", "--timeout", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and word in err[0] and "1000" in err[0]


# --- the verdict is the exit status -----------------------------------------------------------------

def test_a_command_to_a_finished_mission_exits_1_and_says_why(live, endpoint):
    exe, statuses = live(SHORT)
    statuses.wait(lambda s: s.state == S.SUCCEEDED)
    proc = _mission(endpoint, "pause")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and "mission already succeeded: pause ignored" in err[0], proc.stderr
    assert exe.executive.state == S.SUCCEEDED


def test_resume_of_a_running_mission_exits_1_and_a_new_goal_exits_0(live, endpoint):
    exe, statuses = live(LONG)
    statuses.wait(lambda s: s.state == S.RUNNING)
    proc = _mission(endpoint, "resume")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stderr.strip() == "sk8o mission resume: resume ignored: mission is running, not paused"
    proc = _mission(endpoint, "goal", "2.5", "-1")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "goal set to (2.50, -1.00)" in proc.stdout
    assert exe.executive.ctx.goal() == (2.5, -1.0)
    reply = statuses.wait(lambda s: s.command_reply.startswith("goal set"))
    assert reply.command_accepted and len(reply.command_id) >= 16, "sk8o mission picks a unique request id"


def test_an_executive_that_never_answers_the_command_gives_exit_1(bus, endpoint):
    """An executive that publishes statuses but no verdict for this command (an old one, or a hung
    tick) does not count as an answer."""
    fake = Node("executive", bus)

    def on_command(received) -> None:
        status = m.MissionStatus(mission="old", state=S.RUNNING, reason="started")
        fake.publish("executive/status", status)

    fake.subscribe("executive/command", on_command)
    try:
        proc = _mission(endpoint, "pause", timeout=1.0)
    finally:
        fake.close()
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stderr.strip() == "sk8o mission pause: no executive answered within 1 s"


def test_no_executive_on_the_bus_gives_exit_1(capsys):
    endpoint = free_tcp_endpoint()
    host = Bus(BusConfig.isolated(listen=endpoint))
    try:
        code = sk8o(["mission", "abort", "--connect", endpoint, "--no-scouting", "--timeout", "0.5"])
    finally:
        host.close()
    assert code == 1
    assert "no executive on the bus" in capsys.readouterr().err
