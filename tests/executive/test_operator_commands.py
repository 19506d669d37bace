"""Operator commands on the pure executive: every command gets a verdict, absurd goals are refused."""

from __future__ import annotations

import math

import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from common.received import Received
from executive.mission import load_mission_text
from executive.runtime import Executive, TickResult
from skills.goal_range import GOAL_LIMIT_M, goal_problem
from skills.inputs import InputSnapshot

S = m.MissionStatus
C = m.OperatorCommand
PERIOD_NS = 66_666_667
LONG = "mission: {name: long}\ntree: {wait: {duration_s: 600.0}}\n"  # RUNNING for the whole test
SHORT = "mission: {name: short}\ntree: {log: {message: done}}\n"  # SUCCEEDED on the first tick


class Ticker:
    """A pure Executive ticked on a simulated clock, with commands offered tick by tick."""

    def __init__(self, text: str = LONG, autostart: bool = True) -> None:
        self.executive = Executive(load_mission_text(text, "operator.yaml"), autostart=autostart)
        self.now_ns = 1_000_000_000
        self.seq = 0

    def command(self, action: int, request_id: str = "", x: float | None = None,
                y: float | None = None) -> Received:
        msg = C(action=action, sender="test", request_id=request_id)
        if x is not None and y is not None:
            msg.goal.x, msg.goal.y = x, y
        self.seq += 1
        return Received("executive/command", msg, self.now_ns, self.seq, "test")

    def tick(self, *commands: Received) -> TickResult:
        self.now_ns += PERIOD_NS
        return self.executive.tick(InputSnapshot(now_ns=self.now_ns, commands=commands))

    def send(self, action: int, request_id: str = "r", x: float | None = None,
             y: float | None = None) -> TickResult:
        return self.tick(self.command(action, request_id, x, y))


def _goal_of(result: TickResult) -> tuple[float, float] | None:
    return (result.status.goal.x, result.status.goal.y) if result.status.HasField("goal") else None


# --- goals ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("x, y, word", [
    (math.nan, 0.0, "x is not finite"),
    (0.0, math.inf, "y is not finite"),
    (-math.inf, 1.0, "x is not finite"),
    (1e308, 0.0, "outside"),
    (0.0, -1e308, "outside"),
    (GOAL_LIMIT_M + 0.5, 0.0, "outside"),
])
def test_an_absurd_goal_is_refused_and_the_goal_stays(x, y, word):
    t = Ticker()
    t.send(C.SET_GOAL, "good", 2.0, 1.0)
    result = t.send(C.SET_GOAL, "bad", x, y)
    assert _goal_of(result) == (2.0, 1.0)
    assert t.executive.ctx.goal() == (2.0, 1.0)
    assert result.status.command_id == "bad"
    assert not result.status.command_accepted
    assert result.status.command_reply.startswith("goal refused: ")
    assert word in result.status.command_reply
    assert "\n" not in result.status.command_reply
    assert t.executive.state == S.RUNNING


def test_a_goal_at_the_edge_of_the_range_is_accepted():
    t = Ticker()
    result = t.send(C.SET_GOAL, "edge", -GOAL_LIMIT_M, GOAL_LIMIT_M)
    assert result.status.command_accepted, result.status.command_reply
    assert t.executive.ctx.goal() == (-GOAL_LIMIT_M, GOAL_LIMIT_M)
    assert result.status.command_reply.startswith("goal set")


def test_set_goal_without_a_goal_is_refused_rather_than_driving_to_the_origin():
    t = Ticker()
    result = t.send(C.SET_GOAL, "empty")
    assert not result.status.command_accepted
    assert "no goal" in result.status.command_reply
    assert t.executive.ctx.goal() is None


def test_goal_problem_names_the_coordinate():
    assert goal_problem(1.0, -2.0) == ""
    assert "x" in goal_problem(math.nan, 0.0)
    assert "y" in goal_problem(0.0, 1e308) and f"{GOAL_LIMIT_M:g}" in goal_problem(0.0, 1e308)


def test_a_mission_parameter_goal_that_is_not_finite_is_refused_at_load():
    from executive.mission import MissionErrors

    text = ("mission: {name: p}\nparameters:\n  goal: {type: point2, default: {x: 1.0, y: 0.0}}\n"
            "tree: {set_goal: {goal: $goal}}\n")
    for value in ("nan", ".nan", ".inf", "1e400"):
        with pytest.raises(MissionErrors, match="finite"):
            load_mission_text(text, "p.yaml", (f"goal.x={value}",))



def test_a_mission_parameter_goal_outside_the_goal_range_is_refused_at_load():
    from executive.mission import MissionErrors

    text = ("mission: {name: p}\nparameters:\n  goal: {type: point2, default: {x: 1.0, y: 0.0}}\n"
            "tree: {set_goal: {goal: $goal}}\n")
    for value in ("1e308", str(GOAL_LIMIT_M * 2)):
        with pytest.raises(MissionErrors, match="outside the range"):
            load_mission_text(text, "p.yaml", (f"goal.x={value}",))
    with pytest.raises(MissionErrors, match="outside the range"):
        load_mission_text("mission: {name: q}\ntree: {set_goal: {goal: {x: 0.0, y: -5000.0}}}\n", "q.yaml")
    assert load_mission_text(text, "p.yaml", (f"goal.x={GOAL_LIMIT_M}",)) is not None


# --- verdicts -------------------------------------------------------------------------------------

@pytest.mark.parametrize("actions, accepted, reply, state", [
    ((C.PAUSE,), True, "paused", S.PAUSED),
    ((C.PAUSE, C.RESUME), True, "resumed", S.RUNNING),
    ((C.RESUME,), False, "resume ignored: mission is running, not paused", S.RUNNING),
    ((C.PAUSE, C.PAUSE), False, "pause ignored: mission is paused, not running", S.PAUSED),
    ((C.START,), False, "start ignored: mission is running, not waiting for start", S.RUNNING),
    ((C.ABORT,), True, "aborted", S.ABORTED),
    ((C.ABORT, C.RESUME), False, "mission already aborted: resume ignored", S.ABORTED),
    ((C.NONE,), False, "unknown command", S.RUNNING),
])
def test_every_command_gets_a_verdict(actions, accepted, reply, state):
    t = Ticker()
    t.tick()
    for i, action in enumerate(actions):
        result = t.send(action, f"req-{i}")
    assert result.status.command_id == f"req-{len(actions) - 1}"
    assert result.status.command_accepted is accepted
    assert result.status.command_reply.startswith(reply), result.status.command_reply
    assert t.executive.state == state


def test_start_of_an_idle_mission_is_accepted_and_pause_of_it_is_not():
    t = Ticker(autostart=False)
    result = t.send(C.PAUSE, "p")
    assert not result.status.command_accepted
    assert result.status.command_reply == "pause ignored: mission is waiting for start, not running"
    result = t.send(C.START, "s")
    assert result.status.command_accepted and result.status.command_reply == "started"
    assert t.executive.state == S.RUNNING


@pytest.mark.parametrize("action, word", [(C.PAUSE, "pause"), (C.ABORT, "abort"), (C.SET_GOAL, "goal")])
def test_a_command_to_a_finished_mission_says_so_and_changes_nothing(action, word):
    t = Ticker(SHORT)
    t.tick()
    assert t.executive.state == S.SUCCEEDED
    reason = t.executive.reason
    result = t.send(action, "late", 1.0, 1.0)
    assert not result.status.command_accepted
    assert result.status.command_reply == f"mission already succeeded: {word} ignored"
    assert t.executive.state == S.SUCCEEDED and t.executive.reason == reason
    assert t.executive.ctx.goal() is None


def test_the_verdict_counts_as_a_status_change_even_when_the_state_does_not_change():
    t = Ticker()
    t.tick()
    assert not t.tick().status_changed
    result = t.send(C.RESUME, "r1")  # ignored: the state, reason and skill stay the same
    assert result.status_changed
    assert not t.tick().status_changed
    assert t.send(C.RESUME, "r2").status_changed, "a repeated command gets its own verdict"


def test_the_verdict_stays_on_later_statuses_until_the_next_command():
    t = Ticker()
    t.send(C.PAUSE, "p1")
    later = t.tick().status
    assert (later.command_id, later.command_accepted, later.command_reply) == ("p1", True, "paused")


def test_two_commands_in_one_tick_each_get_a_verdict():
    t = Ticker()
    result = t.tick(t.command(C.PAUSE, "a"), t.command(C.RESUME, "b"))
    assert [(r.request_id, r.accepted, r.text) for r in result.replies] == [("a", True, "paused"),
                                                                             ("b", True, "resumed")]
    assert result.status.command_id == "b"
