"""The skill parameter declarations: one place, checked at declaration, classes attached by name."""

from __future__ import annotations

import pytest

import skills.catalogue  # noqa: F401
from skills.spec import SKILLS, Param, SkillSpec, SpecError, attach_behaviour, behaviour_for, check_value

ISSUE_SKILLS = ("initialise_floor_plane", "map_while_stationary", "plan", "follow_carrot",
                "pause_on_excessive_rate", "replan", "stop_on_tracking_loss", "goal_reached", "wait",
                "set_goal", "log")


def test_every_mission_skill_is_registered_with_a_doc() -> None:
    for name in ISSUE_SKILLS:
        assert SKILLS[name].doc


def test_robot_limits_bound_the_driving_parameters() -> None:
    follow = SKILLS["follow_carrot"]
    assert follow.param("max_speed_mps").max == 0.25
    assert follow.param("max_yaw_rate_dps").max == 30.0
    assert SKILLS["replan"].param("period_s").default == 1.5
    assert SKILLS["map_while_stationary"].param("duration_s").default == 7.5


def test_unit_must_be_spelled_in_the_parameter_name() -> None:
    with pytest.raises(SpecError, match="must end in '_mps'"):
        Param("max_speed", "float", unit="m/s")


def test_default_outside_range_is_rejected_at_declaration() -> None:
    with pytest.raises(SpecError, match="above the maximum"):
        Param("speed_mps", "float", unit="m/s", default=1.0, max=0.25)


def test_name_is_reserved_for_the_node_display_name() -> None:
    with pytest.raises(SpecError, match="reserved"):
        SkillSpec("x", (Param("name", "str"),), "doc")


def test_check_value_explains_points_and_ranges() -> None:
    point = Param("goal", "point2", unit="m")
    assert check_value(point, {"x": 1, "y": 2}) == ""
    assert check_value(point, [1.0, 2.0]) == ""
    assert "exactly the keys x and y" in check_value(point, {"x": 1})
    assert "boolean" in check_value(Param("n", "int"), True)
    assert "below the minimum" in check_value(Param("t_s", "float", unit="s", min=0.0), -1.0)


def test_behaviour_class_attaches_to_its_spec_by_name() -> None:
    spec = SKILLS["log"]
    before = spec.behaviour
    try:
        spec.behaviour = None

        @behaviour_for("log")
        class Log:  # stands in for the py_trees behaviour
            pass

        assert spec.behaviour is Log
        with pytest.raises(SpecError, match="already has behaviour"):
            attach_behaviour("log", type("Other", (), {}))
    finally:
        spec.behaviour = before


def test_attaching_to_an_unknown_skill_names_the_registered_ones() -> None:
    with pytest.raises(KeyError, match="follow_carrot"):
        attach_behaviour("follow_carot", object)
