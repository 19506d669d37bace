"""The JSON Schema: generated from the registry, committed up to date, and agreeing with the validator."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from ruamel.yaml import YAML

from executive.mission.loader import TOP_KEYS
from executive.mission.schema import mission_schema, mission_schema_text
from skills.spec import SKILLS

ROOT = Path(__file__).resolve().parents[2]
SCHEMA_FILE = ROOT / "missions" / "mission.schema.json"
SHIPPED = sorted((ROOT / "missions").glob("*.yaml"))


def _conforms(value: Any, schema: dict[str, Any], root: dict[str, Any]) -> bool:
    """A small JSON Schema checker for the keywords the mission schema uses."""
    if "$ref" in schema:
        target = root
        for part in schema["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        if not _conforms(value, target, root):
            return False
    if "anyOf" in schema and not any(_conforms(value, option, root) for option in schema["anyOf"]):
        return False
    if "not" in schema and _conforms(value, schema["not"], root):
        return False
    if "enum" in schema and value not in schema["enum"]:
        return False
    if "type" in schema:
        types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        checks = {"object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list),
                  "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
                  "null": lambda v: v is None,
                  "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
                  "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)}
        if not any(checks[name](value) for name in types):
            return False
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if "minimum" in schema and value < schema["minimum"]:
            return False
        if "maximum" in schema and value > schema["maximum"]:
            return False
    if isinstance(value, str) and "pattern" in schema and not re.search(schema["pattern"], value):
        return False
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0) or len(value) > schema.get("maxItems", len(value)):
            return False
        if "items" in schema and not all(_conforms(item, schema["items"], root) for item in value):
            return False
    if isinstance(value, dict):
        if len(value) < schema.get("minProperties", 0) or len(value) > schema.get("maxProperties", len(value)):
            return False
        if any(key not in value for key in schema.get("required", [])):
            return False
        properties = schema.get("properties", {})
        extra = schema.get("additionalProperties", True)
        for key, item in value.items():
            if "propertyNames" in schema and not _conforms(key, schema["propertyNames"], root):
                return False
            if key in properties:
                if not _conforms(item, properties[key], root):
                    return False
            elif extra is False or (isinstance(extra, dict) and not _conforms(item, extra, root)):
                return False
    return True


def _plain(text: str) -> Any:
    return YAML(typ="safe", pure=True).load(text)


def test_committed_schema_is_up_to_date() -> None:
    assert SCHEMA_FILE.read_text(encoding="utf-8") == mission_schema_text(), \
        "regenerate with: sk8o schema -o missions/mission.schema.json"


def test_schema_top_level_matches_the_loader() -> None:
    schema = mission_schema()
    assert list(schema["properties"]) == list(TOP_KEYS)
    json.dumps(schema)  # serialisable


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_missions_conform_to_the_schema(path: Path) -> None:
    schema = mission_schema()
    assert _conforms(_plain(path.read_text(encoding="utf-8")), schema, schema)


@pytest.mark.parametrize("tree", [
    {"sequence": [{"folow_carrot": {}, "plan": {}}]},
    {"follow_carrot": {"max_speed_mps": 0.4}},
    {"follow_carrot": {"max_speed": 0.2}},
    {"wait": {}},
    {"sequence": []},
    {"plan": {"planner": "dijkstra"}},
])
def test_schema_rejects_what_the_validator_rejects(tree: dict[str, Any]) -> None:
    schema = mission_schema()
    assert not _conforms({"mission": {"name": "m"}, "tree": tree}, schema, schema)


def test_schema_accepts_subtree_calls_by_bare_name_and_with_arguments() -> None:
    schema = mission_schema()
    mission = {"mission": {"name": "m"}, "subtrees": {"go": {"tree": "plan"}},
               "tree": {"sequence": ["go", {"go": {"speed_mps": 0.1}}]}}
    assert _conforms(mission, schema, schema)


def test_schema_describes_every_skill_parameter_with_its_unit() -> None:
    defs = mission_schema()["$defs"]
    for name, spec in SKILLS.items():
        body = defs[name]["properties"][name]
        body = body["anyOf"][0] if "anyOf" in body else body
        for param in spec.params:
            described = body["properties"][param.name]["description"]
            if param.unit and param.type == "float":
                assert param.unit in described
