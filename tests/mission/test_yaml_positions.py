"""common.yamlpos: the one position lookup and "did you mean" suggestion of missions, worlds and the robot config."""

from __future__ import annotations

import ast
import io
from pathlib import Path

import pytest
from ruamel.yaml import YAML
from ruamel.yaml.error import MarkedYAMLError

from common.yamlpos import byte_position, did_you_mean, mark_position, nearest, node_position, problem_position

ROOT = Path(__file__).resolve().parents[2]

DOC = """\
camera:
  width: 640
walls:
  - name: a
  -   name: b
base: &base {x: 1}
merged:
  <<: *base
  y: 2
"""


def _doc():
    return YAML(typ="rt").load(DOC)


def test_node_position_of_a_key_an_item_and_the_node_itself() -> None:
    doc = _doc()
    assert node_position(doc, "camera") == (1, 1)
    assert node_position(doc["camera"], "width") == (2, 3)
    assert node_position(doc["walls"], 1) == (5, 7)
    assert node_position(doc["walls"][1], None) == (5, 7)  # no such key: the mapping itself
    assert node_position(doc["walls"], 7) == (4, 3)  # no such item: the list itself


def test_node_position_falls_back_to_the_default() -> None:
    doc = _doc()
    assert node_position(doc["merged"], "x") == (1, 1)  # merged in with <<: no position of its own
    assert node_position(None, "x") == (1, 1)
    assert node_position(42, 0, default=(0, 0)) == (0, 0)


def test_mark_and_problem_positions_count_from_one() -> None:
    with pytest.raises(MarkedYAMLError) as caught:
        YAML(typ="safe", pure=True).load(io.StringIO("a: [1, 2\nb: 3\n"))
    line, column = problem_position(caught.value)
    assert line >= 2 and column >= 1
    assert mark_position(caught.value.problem_mark) == (line, column)
    assert mark_position(None) == (1, 1)
    assert mark_position(None, default=(0, 0)) == (0, 0)


def test_byte_position_counts_lines_and_bytes_from_one() -> None:
    data = b"a: 1\nbb: \xff\n"
    assert byte_position(data, data.index(b"\xff")) == (2, 5)
    assert byte_position(data, 0) == (1, 1)


def test_nearest_and_did_you_mean() -> None:
    assert nearest("cammera", ["camera", "lcm", "bus"]) == "camera"
    assert nearest("zzz", ["camera", "lcm"]) is None
    assert nearest("x" * 200, ["x" * 199]) is None  # too long to be a misspelt name
    many = [f"name{i}" for i in range(5000)] + ["duration_s"]
    assert nearest("duraton_s", many) == "duration_s"
    assert did_you_mean("texure", ("texture", "name")) == "; did you mean 'texture'?"
    assert did_you_mean("qqq", ("texture", "name")) == ""


def test_worlds_robot_config_and_missions_suggest_alike(tmp_path: Path) -> None:
    from executive.mission import validate_text
    from robot.config import RobotConfigError, parse_robot_config
    from sim.world import WorldError, load_world

    world = tmp_path / "w.yaml"
    world.write_text("size_m: [4, 4]\nstart: {x: 1, y: 1}\nnmae: room\n")
    with pytest.raises(WorldError) as caught:
        load_world(world)
    assert str(caught.value).endswith(":3:1: nmae: unknown key, expected one of name, description, size_m, "
                                      "ceiling_height_m, seed, start, goals, walls, boxes, cylinders, shiny, actors; "
                                      "did you mean 'name'?")
    with pytest.raises(RobotConfigError) as caught:
        parse_robot_config("camera:\n  widht: 640\n", "r.yaml")
    assert str(caught.value).startswith("r.yaml:2:3: camera.widht: unknown key, expected one of ")
    assert str(caught.value).endswith("; did you mean 'width'?")
    errors = validate_text("mission: {name: m}\ntree: {wait: {duration_s: 1, duraton_s: 2}}\n", "m.yaml")
    assert [(e.line, e.column, e.suggestion) for e in errors] == [(2, 30, "duration_s")]


@pytest.mark.parametrize("path", ["sim/world.py", "robot/config.py", "executive/mission/errors.py",
                                  "executive/mission/yamlsource.py", "executive/mission/loader.py"])
def test_the_helpers_are_not_copied_again(path: str) -> None:
    source = (ROOT / path).read_text(encoding="utf-8")
    imported = {alias.name for node in ast.walk(ast.parse(source)) if isinstance(node, ast.Import)
                for alias in node.names}
    assert "difflib" not in imported, f"{path}: use common.yamlpos.nearest / did_you_mean"
    for copied in (".lc.key(", ".lc.item(", "get_close_matches"):
        assert copied not in source, f"{path}: use common.yamlpos ({copied})"
