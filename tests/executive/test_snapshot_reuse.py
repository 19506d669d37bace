"""A snapshot rewrites only the nodes that changed since the last one, and still shows every change."""

from __future__ import annotations

from tests.executive.harness import TEST_MISSION, open_room
from tests.executive.scripted import ScriptedRobot
from tests.executive.test_tree_snapshot import _expected_nodes


def test_feedback_and_names_changed_between_ticks_show_in_the_next_snapshot():
    robot = ScriptedRobot(TEST_MISSION)
    robot.set_grid(*open_room())
    original = [b.name for b in robot.executive.nodes]
    for i in range(40):
        for k, b in enumerate(robot.executive.nodes):  # changes made outside any skill's update()
            if i % 3 == 1:
                b.feedback_message = ""  # a node that said something goes quiet
            if i % 5 == 2:
                b.name = f"{original[k]} (renamed {i})"
            elif i % 5 == 4:
                b.name = original[k]  # and back: the snapshot shows the original name again
        result = robot.tick()
        assert list(result.snapshot.nodes) == _expected_nodes(robot.executive), f"tick {i}"


def test_two_executives_of_one_mission_keep_their_own_node_states():
    first, second = ScriptedRobot(TEST_MISSION), ScriptedRobot(TEST_MISSION)
    first.set_grid(*open_room())
    second.set_grid(*open_room())
    for _ in range(20):
        first.tick()
    fresh = second.tick()  # its first tick: nothing of the other executive's states
    assert list(fresh.snapshot.nodes) == _expected_nodes(second.executive)
