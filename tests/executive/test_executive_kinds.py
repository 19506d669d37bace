"""Every composite and decorator of the mission language, built and ticked on the pure executive."""

from __future__ import annotations

import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from executive.mission.kinds import KINDS
from tests.executive.harness import open_room
from tests.executive.scripted import ScriptedRobot

S = m.MissionStatus
AT_GOAL = "{goal_reached: {goal: {x: 0.0, y: 0.0}}}"  # SUCCESS: the robot stands there
AWAY = "{goal_reached: {goal: {x: 5.0, y: 0.0}}}"  # FAILURE


def _run(tree: str, seconds: float = 3.0) -> ScriptedRobot:
    robot = ScriptedRobot(f"mission: {{name: kinds}}\ntree: {tree}\n")
    robot.set_grid(*open_room())
    robot.run(seconds)
    return robot


CASES = {
    "sequence": (f"{{sequence: {{children: [{AT_GOAL}, {{wait: {{duration_s: 0.5}}}}]}}}}", S.SUCCEEDED),
    "fallback": (f"{{fallback: {{children: [{AWAY}, {AT_GOAL}]}}}}", S.SUCCEEDED),
    "reactive_sequence": (f"{{reactive_sequence: {{children: [{AT_GOAL}, {{wait: {{duration_s: 0.5}}}}]}}}}",
                          S.SUCCEEDED),
    "reactive_fallback": (f"{{reactive_fallback: {{children: [{AWAY}, {AT_GOAL}]}}}}", S.SUCCEEDED),
    "parallel": (f"{{parallel: {{policy: success_on_one, children: [{{wait: {{duration_s: 60.0}}}}, {AT_GOAL}]}}}}",
                 S.SUCCEEDED),
    "timeout": ("{timeout: {duration_s: 1.0, child: {wait: {duration_s: 60.0}}}}", S.FAILED),
    "retry": (f"{{retry: {{attempts: 2, child: {AWAY}}}}}", S.FAILED),
    "recovery": (f"{{recovery: {{attempts: 2, child: {AWAY}, recovery: {{wait: {{duration_s: 0.2}}}}}}}}", S.FAILED),
    "repeat": ("{repeat: {count: 3, child: {wait: {duration_s: 0.2}}}}", S.SUCCEEDED),
    "rate": ("{rate: {frequency_hz: 2.0, child: {wait: {duration_s: 1.0}}}}", S.SUCCEEDED),
    "guard": (f"{{guard: {{condition: {AT_GOAL}, child: {{wait: {{duration_s: 0.5}}}}}}}}", S.SUCCEEDED),
    "while": (f"{{while: {{condition: {AWAY}, child: {{wait: {{duration_s: 0.5}}}}}}}}", S.FAILED),
    "invert": (f"{{invert: {{child: {AWAY}}}}}", S.SUCCEEDED),
    "force_success": (f"{{force_success: {{child: {AWAY}}}}}", S.SUCCEEDED),
}


def test_every_kind_has_a_case():
    assert set(CASES) == set(KINDS)


@pytest.mark.parametrize("kind", sorted(CASES))
def test_each_kind_builds_and_ticks_to_its_outcome(kind):
    tree, expected = CASES[kind]
    robot = _run(tree)
    assert robot.executive.state == expected, robot.executive.reason
    assert all(c == (0.0, 0.0) for c in robot.commands), "no skill here drives"


def test_rate_ticks_its_child_at_most_once_per_period_and_keeps_its_status_between():
    robot = ScriptedRobot("mission: {name: r}\ntree: {rate: {period_s: 0.5, child: {wait: {duration_s: 1.2}}}}\n")
    robot.set_grid(*open_room())
    feedback = []
    for _ in range(12):  # 0.8 s at 15 Hz
        result = robot.tick()
        feedback.append(next(n.feedback for n in result.snapshot.nodes if n.kind == "wait"))
    # The wait's own feedback changes only on the ticks it is ticked: twice in 0.8 s at 2 Hz.
    assert len(set(feedback)) == 2
    assert robot.executive.state == S.RUNNING


def test_recovery_runs_its_branch_between_attempts():
    robot = _run(f"{{recovery: {{attempts: 3, child: {AWAY}, recovery: {{log: {{message: again}}}}}}}}", 1.0)
    assert robot.executive.root.failures == 3
    assert robot.executive.reason.startswith("goal_reached")
