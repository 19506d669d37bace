"""Scenario files: the shipped ones load, bad ones get positioned errors, `vary:` expands as documented."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.mission import load_mission
from scenarios.execute import run_inputs
from scenarios.expand import RunOptions, expand
from scenarios.loader import ScenarioErrors, find_scenario_files, load_scenario
from scenarios.model import WorldRef
from scenarios.schema import scenario_schema_text
from tests.conftest import REPO

SHIPPED = sorted((REPO / "missions" / "scenarios").glob("*.yaml"))
MISSION = (REPO / "missions" / "reach_goal.yaml").as_posix()


def _write(tmp_path: Path, text: str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _errors(path: Path) -> list[str]:
    with pytest.raises(ScenarioErrors) as info:
        load_scenario(path)
    return [str(e) for e in info.value.errors]


def test_the_shipped_schema_file_is_the_generated_one():
    shipped = (REPO / "scenarios" / "scenario.schema.json").read_text(encoding="utf-8")
    assert shipped == scenario_schema_text(), \
        "regenerate with: sk8o schema --scenario -o scenarios/scenario.schema.json"
    assert json.loads(shipped)["required"] == ["scenario", "mission"]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_every_shipped_scenario_loads_and_expands(path):
    scenario = load_scenario(path)
    assert scenario.name == path.stem
    runs = expand(scenario)
    assert runs and all(r.scenario == scenario.name for r in runs)


def test_a_folder_yields_its_scenario_files_only(tmp_path):
    _write(tmp_path, f"scenario: {{name: a}}\nmission: {MISSION}\n", "a.yaml")
    _write(tmp_path, "mission: {name: not a scenario}\n", "mission.yaml")
    (tmp_path / "sub").mkdir()
    _write(tmp_path / "sub", f"scenario: {{name: b}}\nmission: {MISSION}\n", "b.yml")
    assert [p.name for p in find_scenario_files([tmp_path])] == ["a.yaml", "b.yml"]


def test_schema_violations_are_positioned_with_suggestions(tmp_path):
    path = _write(tmp_path, f"""scenario:
  name: s
mission: {MISSION}
run: {{pose_source: truht}}
events:
  - when: {{at_s: 3, nearr: 1}}
    do: {{cover_camera: {{for_s: 1}}}}
  - do: {{kill_node: {{node: sim}}}}
  - do: {{}}
expect:
  replans: {{min: x}}
""")
    errors = _errors(path)
    assert any(e.startswith(f"{path}:4:7: error: run.pose_source: expected one of slam, truth") and "truth?" in e
               for e in errors), errors
    assert any(e.startswith(f"{path}:6:21: error: events[0].when: unknown key 'nearr'") and "did you mean near?" in e
               for e in errors), errors
    assert any(":8:" in e and "events[1].do.kill_node.node: expected one of perception, executive, arbiter" in e
               for e in errors), errors
    assert any(":9:" in e and "events[2].do: expected exactly one action" in e for e in errors), errors
    assert any(":11:" in e and "expect.replans.min: expected an integer" in e for e in errors), errors


def test_what_the_schema_cannot_say_is_positioned_too(tmp_path):
    path = _write(tmp_path, f"""scenario: {{name: s}}
mission: {MISSION}
world: labb
parameters: {{max_speed_mps: 9}}
expect:
  reason: "(("
  messages:
    - {{topic: plan/pathh}}
    - {{topic: slam/tracking, where: {{state: LOSTT, foo: 1}}}}
vary:
  parameters: {{max_speed_mps: [0.1, 5]}}
""")
    errors = _errors(path)
    expected = [
        (":3:1:", "world: the world does not load", "did you mean 'lab'?"),
        (":4:14:", "parameters.max_speed_mps: 9 m/s is above the maximum 0.25 m/s", ""),
        (":6:3:", "expect.reason: not a regular expression", ""),
        (":8:8:", "expect.messages[0].topic: no topic 'plan/pathh' on the bus", "did you mean plan/path?"),
        (":9:38:", "where.state: expected one of UNKNOWN, INITIALISING, OK, LOST, RELOCALISED", "LOST?"),
        (":9:52:", "where.foo: TrackingStatus has no field 'foo'", ""),
        (":11:37:", "vary.parameters.max_speed_mps[1]: 5 m/s is above the maximum", ""),
    ]
    for where, text, hint in expected:
        assert any(where in e and text in e and hint in e for e in errors), (where, text, errors)


def test_a_missing_mission_and_unreadable_files_are_errors_not_tracebacks(tmp_path):
    path = _write(tmp_path, "scenario: {name: s}\nmission: nowhere.yaml\n")
    assert any(":2:1: error: mission: no mission file 'nowhere.yaml'" in e for e in _errors(path))
    assert "does not exist" in _errors(tmp_path / "absent.yaml")[0]
    assert "YAML syntax error" in _errors(_write(tmp_path, "scenario: [\n", "broken.yaml"))[0]
    assert "is a directory" in _errors(tmp_path)[0] or "not a regular file" in _errors(tmp_path)[0]


def test_mission_errors_point_into_the_mission_file(tmp_path):
    mission = _write(tmp_path, "mission: {name: m}\ntree: {wiat: {duration_s: 1}}\n", "m.yaml")
    path = _write(tmp_path, "scenario: {name: s}\nmission: m.yaml\n")
    errors = _errors(path)
    assert any(e.startswith(f"{mission.resolve()}:2:") for e in errors), errors


def test_vary_expands_every_combination_in_file_order(tmp_path):
    path = _write(tmp_path, f"""scenario: {{name: sweep}}
mission: {MISSION}
run: {{seed: 4, pose_source: truth, resolution: 320x240}}
vary:
  seed: [1, 2]
  parameters: {{max_speed_mps: [0.1, 0.2], attempts: [1]}}
""")
    runs = expand(load_scenario(path))
    assert [r.run_id for r in runs] == [
        "sweep[seed=1,max_speed_mps=0.1,attempts=1]", "sweep[seed=1,max_speed_mps=0.2,attempts=1]",
        "sweep[seed=2,max_speed_mps=0.1,attempts=1]", "sweep[seed=2,max_speed_mps=0.2,attempts=1]"]
    assert [r.seed for r in runs] == [1, 1, 2, 2]
    assert runs[1].parameters == {"max_speed_mps": 0.2, "attempts": 1}
    assert runs[0].resolution == (320, 240) and runs[0].pose_source == "truth"
    forced = expand(load_scenario(path), RunOptions(resolution=(160, 120), pose_source="slam", max_sim_s=9.0))
    assert forced[0].resolution == (160, 120) and forced[0].pose_source == "slam" and forced[0].max_sim_s == 9.0


def test_vary_generated_worlds_and_goals_from_the_world(tmp_path):
    path = _write(tmp_path, f"""scenario: {{name: offices}}
mission: {MISSION}
goals_from_world: {{goal: goal0}}
vary:
  world: {{generate: office, count: 3, seed: 10}}
""")
    runs = expand(load_scenario(path))
    assert [r.world for r in runs] == [WorldRef(generate="office", seed=s) for s in (10, 11, 12)]
    assert [r.run_id for r in runs] == ["offices[world=office-10]", "offices[world=office-11]",
                                        "offices[world=office-12]"]
    assert runs[0].overrides({"goal0": (1.0, -2.5)}) == ("goal={x: 1.0000, y: -2.5000}",)


def test_a_world_path_is_read_relative_to_the_scenario(tmp_path):
    world = (REPO / "sim" / "worlds" / "empty.yaml").read_text(encoding="utf-8")
    (tmp_path / "w").mkdir()
    _write(tmp_path / "w", world, "room.yaml")
    path = _write(tmp_path, f"scenario: {{name: s}}\nmission: {MISSION}\nworld: w/room.yaml\n")
    assert load_scenario(path).world == WorldRef(ref=str((tmp_path / "w" / "room.yaml").resolve()))


def test_an_inline_mission_is_checked_and_its_errors_point_at_the_scenario(tmp_path):
    good = _write(tmp_path, """scenario: {name: inline}
mission:
  mission: {name: wait_a_bit, world: lab}
  tree: {wait: {duration_s: 1.0}}
""")
    scenario = load_scenario(good)
    assert scenario.mission_path is None and "wait_a_bit" in (scenario.mission_text or "")
    inputs = run_inputs(expand(scenario)[0], tmp_path / "out")  # what a worker runs: the text as a file
    assert load_mission(inputs.mission).name == "wait_a_bit"
    bad = _write(tmp_path, """scenario: {name: inline}
mission:
  mission: {name: m}
  tree: {wiat: {duration_s: 1.0}}
""", "bad.yaml")
    (error,) = _errors(bad)
    assert error.startswith(f"{bad}:2:1: error: mission: the inline mission: line "), error
    assert "wiat" in error


def test_moving_or_removing_an_object_the_world_does_not_have_is_positioned(tmp_path):
    path = _write(tmp_path, f"""scenario: {{name: s}}
mission: {MISSION}
world: lab
events:
  - do: {{spawn_box: {{name: dropped, centre: [1, 1], size: [0.5, 0.5], height_m: 0.5}}}}
  - do: {{move: {{name: dropped, to: [2, 2]}}}}
  - do: {{remove: {{name: droped}}}}
  - do: {{remove: {{name: dropped}}}}
  - do: {{move: {{name: dropped, to: [3, 3]}}}}
  - do: {{spawn_cylinder: {{name: crate, centre: [1, 1], radius_m: 0.2, height_m: 0.5}}}}
""")
    errors = _errors(path)
    assert len(errors) == 3, errors
    assert ":10:" in errors[2] and "world 'lab' already has an object 'crate'" in errors[2]
    assert ":7:19:" in errors[0] and "events[2].do.remove.name: no object 'droped' in world 'lab'" in errors[0]
    assert "did you mean dropped?" in errors[0]
    assert ":9:" in errors[1] and "events[4].do.move.name: no object 'dropped'" in errors[1]


def test_variations_that_multiply_past_the_bound_are_refused_before_expanding(tmp_path):
    path = _write(tmp_path, f"""scenario: {{name: huge}}
mission: {MISSION}
vary:
  seed: {{count: 10000}}
  world: {{generate: office, count: 10000}}
""")
    (error,) = _errors(path)
    assert ":3:1: error: vary: the variations make 100000000 runs, more than the 10000" in error
