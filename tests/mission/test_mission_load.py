"""Loading valid missions: the NodeSpec tree the executive builds from, with values and positions."""

from __future__ import annotations

from pathlib import Path

import pytest

from executive.mission import Mission, MissionErrors, NodeSpec, load_mission, load_mission_text
from skills.spec import SKILLS

MISSIONS_DIR = Path(__file__).resolve().parents[2] / "missions"
SHIPPED = sorted(MISSIONS_DIR.glob("*.yaml"))


def _find(mission: Mission, kind: str) -> list[NodeSpec]:
    return [node for node in mission.tree.walk() if node.kind == kind]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_mission_loads_with_a_position_on_every_node(path: Path) -> None:
    mission = load_mission(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    for node in mission.tree.walk():
        assert node.file == str(path)
        text = lines[node.line - 1][node.column - 1:]
        # every node points at its own kind (or, for a bare name, at the name) in the file
        assert text.startswith(node.kind), (node.kind, node.line, node.column)


def test_shipped_missions_include_the_three_scenarios() -> None:
    assert {"reach_goal", "waypoints", "explore_and_return"} <= {path.stem for path in SHIPPED}


def _ancestors(root: NodeSpec, target: NodeSpec) -> list[NodeSpec]:
    for child in root.children:
        if child is target:
            return [root]
        below = _ancestors(child, target)
        if below:
            return [root, *below]
    return []


def _guarded_by(mission: Mission, node: NodeSpec) -> set[str]:
    """The conditions of the guards whose guarded child (not condition) holds `node`."""
    return {guard.children[0].kind for guard in _ancestors(mission.tree, node)
            if guard.kind in ("guard", "while") and any(n is node for n in guard.children[1].walk())}


def test_reach_goal_maps_while_stationary_before_driving_under_the_guards() -> None:
    mission = load_mission(MISSIONS_DIR / "reach_goal.yaml")
    steps = [child.kind for child in mission.tree.children]
    assert steps.index("initialise_floor_plane") < steps.index("map_while_stationary") < steps.index("recovery")
    (mapping,) = _find(mission, "map_while_stationary")
    assert mapping.params["duration_s"] == 7.5
    (replan,) = _find(mission, "replan")
    (follow,) = _find(mission, "follow_carrot")
    (reached,) = _find(mission, "goal_reached")
    assert replan.params["period_s"] == 1.5
    # replanning is held on excessive rate and stopped on tracking loss; the carrot stops on tracking loss
    assert _guarded_by(mission, replan) == {"stop_on_tracking_loss", "pause_on_excessive_rate"}
    assert _guarded_by(mission, follow) == {"stop_on_tracking_loss"}
    assert _guarded_by(mission, reached) == {"stop_on_tracking_loss"}
    (drive,) = _find(mission, "parallel")
    assert drive.params["policy"] == "success_on_one"
    assert {replan.line, follow.line} <= {n.line for n in drive.walk()}
    # the drive is retried with recovery actions between attempts
    (recovery,) = _find(mission, "recovery")
    drive_attempt, recover = recovery.children
    assert drive.line in {n.line for n in drive_attempt.walk()}
    assert {"back_up", "clear_local_map"} <= {n.kind for n in recover.walk()}


def test_skill_defaults_are_filled_in_and_ints_become_floats() -> None:
    mission = load_mission_text("mission: {name: m}\ntree: {follow_carrot: {lookahead_m: 1}}\n")
    params = mission.tree.params
    assert params["lookahead_m"] == 1.0 and isinstance(params["lookahead_m"], float)
    for param in SKILLS["follow_carrot"].params:
        if param.default is not None:
            assert param.name in params
    assert list(params) == [p.name for p in SKILLS["follow_carrot"].params if p.name in params]


def test_references_substitute_parameters_and_their_fields() -> None:
    text = """
mission: {name: m}
parameters:
  goal: {type: point2, default: {x: 4.0, y: -1.0}}
  speed_mps: 0.2
tree:
  sequence:
    - set_goal: {goal: [$goal.x, 2]}
    - follow_carrot: {max_speed_mps: $speed_mps}
    - log: {message: "$$5 is not a reference"}
"""
    mission = load_mission_text(text)
    set_goal, follow, log = mission.tree.children
    assert set_goal.params["goal"] == {"x": 4.0, "y": 2.0}
    assert follow.params["max_speed_mps"] == 0.2
    assert log.params["message"] == "$5 is not a reference"
    assert mission.parameters == {"goal": {"x": 4.0, "y": -1.0}, "speed_mps": 0.2}


def test_set_override_changes_a_point_field_and_reaches_the_tree() -> None:
    default_y = load_mission(MISSIONS_DIR / "reach_goal.yaml").parameters["goal"]["y"]
    mission = load_mission(MISSIONS_DIR / "reach_goal.yaml", ["goal.x=2.5", "max_speed_mps=0.1"])
    assert mission.parameters["goal"] == {"x": 2.5, "y": default_y}
    (set_goal,) = _find(mission, "set_goal")
    assert set_goal.params["goal"] == {"x": 2.5, "y": default_y}
    (follow,) = _find(mission, "follow_carrot")
    assert follow.params["max_speed_mps"] == 0.1


def test_set_override_replaces_a_whole_list() -> None:
    mission = load_mission(MISSIONS_DIR / "waypoints.yaml", ["waypoints=[{x: 1, y: 1}, {x: 2, y: 2}, [3, 3]]"])
    goals = [node.params["waypoints"][node.params["index"]] for node in _find(mission, "set_goal")]
    assert goals == [{"x": 1.0, "y": 1.0}, {"x": 2.0, "y": 2.0}, {"x": 3.0, "y": 3.0}]


def test_set_override_that_breaks_a_skill_limit_is_an_error_at_the_use() -> None:
    text = "mission: {name: m}\nparameters: {speed_mps: 0.2}\ntree: {follow_carrot: {max_speed_mps: $speed_mps}}\n"
    with pytest.raises(MissionErrors) as caught:
        load_mission_text(text, "m.yaml", ["speed_mps=0.3"])
    (error,) = caught.value.errors
    assert (error.line, error.column) == (3, 39)
    assert "above the maximum 0.25 m/s" in error.message and "$speed_mps = 0.3" in error.message


def test_subtree_calls_expand_with_their_arguments() -> None:
    mission = load_mission(MISSIONS_DIR / "explore_and_return.yaml")
    legs = [child for child in mission.tree.children if child.category == "subtree"]
    assert [leg.name for leg in legs] == ["out to the goal", "back to the start"]
    targets = [_goal_of(leg) for leg in legs]
    assert targets == [mission.parameters["goal"], mission.parameters["start"]]
    for leg in legs:
        assert len(leg.children) == 1


def _goal_of(node: NodeSpec) -> dict[str, float]:
    return next(n.params["goal"] for n in node.walk() if n.kind == "set_goal")


def test_subtree_errors_name_the_call_that_caused_them() -> None:
    text = """mission: {name: m}
subtrees:
  go:
    parameters: {speed_mps: {type: float, default: 0.1}}
    tree: {follow_carrot: {max_speed_mps: $speed_mps}}
tree:
  sequence:
    - go
    - go: {speed_mps: 0.9}
"""
    with pytest.raises(MissionErrors) as caught:
        load_mission_text(text, "m.yaml")
    (error,) = caught.value.errors
    assert (error.line, error.column) == (5, 43)
    assert error.message.endswith("(in subtree go called at line 9)")


def test_composite_accepts_list_or_mapping_form() -> None:
    as_list = load_mission_text("mission: {name: m}\ntree: {sequence: [plan, goal_reached]}\n")
    as_map = load_mission_text("mission: {name: m}\ntree: {sequence: {name: steps, children: [plan]}}\n")
    assert [c.kind for c in as_list.tree.children] == ["plan", "goal_reached"]
    assert (as_list.tree.name, as_map.tree.name) == ("sequence", "steps")
    assert [c.kind for c in as_map.tree.children] == ["plan"]


def test_guard_children_are_condition_then_child() -> None:
    mission = load_mission_text(
        "mission: {name: m}\ntree: {while: {condition: goal_reached, child: {wait: {duration_s: 1}}}}\n")
    assert [c.kind for c in mission.tree.children] == ["goal_reached", "wait"]


def test_loading_missing_file_is_a_mission_error() -> None:
    with pytest.raises(MissionErrors) as caught:
        load_mission("/nonexistent/mission.yaml")
    assert "cannot read the mission file" in caught.value.errors[0].message
