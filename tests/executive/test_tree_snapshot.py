"""The tree snapshot of every tick carries each behaviour's state at the end of that tick."""

from __future__ import annotations

from bus_schemas import sk8o_msgs_pb2 as m
from tests.executive.harness import TEST_MISSION, open_room
from tests.executive.scripted import ScriptedRobot


def _expected_nodes(executive) -> list[m.TreeNode]:
    """The nodes built one by one from the behaviours, the way the snapshot is defined."""
    ids = {id(b): i + 1 for i, b in enumerate(executive.nodes)}
    return [m.TreeNode(id=ids[id(b)], parent_id=ids.get(id(b.parent), 0) if b.parent is not None else 0,
                       name=b.name, kind=getattr(b, "sk8o_kind", type(b).__name__), status=b.status.name,
                       feedback=b.feedback_message or "")
            for b in executive.nodes]


def test_every_snapshot_node_matches_its_behaviour_tick_for_tick():
    robot = ScriptedRobot(TEST_MISSION)
    robot.set_grid(*open_room())
    statuses = set()
    for i in range(60):
        if i == 30:  # a behaviour renamed while the mission runs shows its new name from then on
            robot.executive.nodes[0].name = "renamed while running"
        result = robot.tick()
        assert list(result.snapshot.nodes) == _expected_nodes(robot.executive)
        assert result.snapshot.root_status == robot.executive.root.status.name
        statuses |= {n.status for n in result.snapshot.nodes}
    assert result.snapshot.nodes[0].name == "renamed while running"
    assert {"RUNNING", "SUCCESS", "INVALID"} <= statuses
    assert any(n.feedback for n in result.snapshot.nodes)
