"""JSON Schema of the mission format, generated from the skill registry and the node kinds.

Editors (VS Code YAML, JetBrains) use it to autocomplete skill names and parameters and to show each
parameter's unit, range and doc. The validator stays the authority: a schema cannot express references
into declared parameters, subtree arguments or recursive subtrees, and since subtree names are the
mission's own, a misspelt skill name looks like a subtree call to the schema (the validator catches it).
"""

from __future__ import annotations

import json
from typing import Any

import skills.catalogue  # noqa: F401  (registers the skills)
from executive.mission.kinds import KINDS, KindSpec
from executive.mission.loader import HEADER_KEYS
from skills.spec import PARAM_TYPES, SKILLS, Param, SkillSpec

__all__ = ["mission_schema", "mission_schema_text", "SCHEMA_ID"]

SCHEMA_ID = "https://sk8o.invalid/mission.schema.json"
_REF = {"$ref": "#/$defs/reference"}


def _param_schema(param: Param) -> dict[str, Any]:
    schema: dict[str, Any]
    if param.type in ("float", "int"):
        schema = {"type": "number" if param.type == "float" else "integer"}
        if param.min is not None:
            schema["minimum"] = param.min
        if param.max is not None:
            schema["maximum"] = param.max
    elif param.type == "bool":
        schema = {"type": "boolean"}
    elif param.type == "str":
        schema = {"type": "string", "enum": list(param.choices)} if param.choices else {"type": "string"}
    elif param.type == "point2":
        schema = {"$ref": "#/$defs/point2"}
    else:
        schema = {"type": "array", "items": {"$ref": "#/$defs/point2"}}
        if param.min is not None:
            schema["minItems"] = int(param.min)
        if param.max is not None:
            schema["maxItems"] = int(param.max)
    result: dict[str, Any] = {"anyOf": [schema, _REF]}
    description = param.doc
    described = param.describe()
    result["description"] = f"{description} ({described})" if description else described
    if param.default is not None:
        result["default"] = param.default
    return result


def _body_schema(params: tuple[Param, ...], slots: tuple[str, ...], doc: str) -> dict[str, Any]:
    properties: dict[str, Any] = {"name": {"type": "string", "description": "display name of this node"}}
    for param in params:
        properties[param.name] = _param_schema(param)
    for slot in slots:
        if slot == "children":
            properties[slot] = {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/node"}}
        else:
            properties[slot] = {"$ref": "#/$defs/node"}
    required = [param.name for param in params if param.required] + [s for s in slots]
    body: dict[str, Any] = {"type": "object", "description": doc, "properties": properties,
                            "additionalProperties": False}
    if required:
        body["required"] = required
    return body


def _node_schema(name: str, body: dict[str, Any], doc: str, allow_null: bool,
                 allow_list: bool) -> dict[str, Any]:
    options: list[dict[str, Any]] = [body]
    if allow_null:
        options.append({"type": "null"})
    if allow_list:
        options.append({"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/node"}})
    value = options[0] if len(options) == 1 else {"anyOf": options}
    return {"type": "object", "description": doc, "properties": {name: value}, "required": [name],
            "additionalProperties": False}


def _skill_def(spec: SkillSpec) -> dict[str, Any]:
    """A skill's node: its parameters, and its blackboard ports as annotations (x-reads, x-writes) and in
    the description an editor shows on hover."""
    doc = f"{spec.doc} Blackboard: {spec.ports_text()}."
    body = _body_schema(spec.params, (), doc)
    allow_null = not any(param.required for param in spec.params)
    node = _node_schema(spec.name, body, f"{spec.category}: {doc}", allow_null, allow_list=False)
    if spec.declares_ports:
        node["x-reads"] = list(spec.reads or ())
        node["x-writes"] = list(spec.writes or ())
    return node


def _kind_def(kind: KindSpec) -> dict[str, Any]:
    body = _body_schema(kind.params, kind.slots, kind.doc)
    return _node_schema(kind.name, body, f"{kind.category}: {kind.doc}", allow_null=False,
                        allow_list=kind.category == "composite")


def _declaration_schema() -> dict[str, Any]:
    declaration = {
        "type": "object",
        "properties": {
            "type": {"enum": list(PARAM_TYPES)},
            "default": {"description": "the value unless overridden with --set name=value"},
            "unit": {"type": "string"},
            "min": {"type": "number"},
            "max": {"type": "number"},
            "doc": {"type": "string"},
            "choices": {"type": "array", "items": {"type": "string"}},
        },
        "additionalProperties": False,
    }
    return {"anyOf": [declaration, {"type": ["number", "string", "boolean", "array"]},
                      {"$ref": "#/$defs/point2"}]}


def mission_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a mission file, from the registered skills and node kinds."""
    builtin = [*KINDS, *SKILLS]
    defs: dict[str, Any] = {
        "reference": {"type": "string", "pattern": r"^\$[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*$",
                      "description": "$name or $name.field: a declared parameter or subtree argument"},
        "point2": {
            "description": "a point in the map frame, metres",
            "anyOf": [
                {"type": "object",
                 "properties": {"x": {"anyOf": [{"type": "number"}, _REF]},
                                "y": {"anyOf": [{"type": "number"}, _REF]}},
                 "required": ["x", "y"], "additionalProperties": False},
                {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
            ],
        },
        "declaration": _declaration_schema(),
        "node": {"anyOf": [
            {"enum": [name for name, spec in SKILLS.items() if not any(p.required for p in spec.params)],
             "description": "a skill with its default parameters"},
            *[{"$ref": f"#/$defs/{name}"} for name in builtin],
            {"$ref": "#/$defs/subtree_call"},
            {"type": "string", "pattern": r"^[A-Za-z_][A-Za-z0-9_]*$", "not": {"enum": list(KINDS)},
             "description": "a subtree called with its default arguments"},
        ]},
        "subtree_call": {
            "description": "a call of a subtree declared under 'subtrees', with its arguments",
            "type": "object", "minProperties": 1, "maxProperties": 1,
            "propertyNames": {"not": {"enum": builtin}},
            "additionalProperties": {"anyOf": [{"type": "object"}, {"type": "null"}]},
        },
    }
    for kind in KINDS.values():
        defs[kind.name] = _kind_def(kind)
    for spec in SKILLS.values():
        defs[spec.name] = _skill_def(spec)
    header = {"type": "object", "required": ["name"], "additionalProperties": False,
              "properties": {key: {"type": "string"} for key in HEADER_KEYS}}
    subtree = {"type": "object", "required": ["tree"], "additionalProperties": False,
               "properties": {"description": {"type": "string"},
                              "parameters": {"type": "object",
                                             "additionalProperties": {"$ref": "#/$defs/declaration"}},
                              "tree": {"$ref": "#/$defs/node"}}}
    top = {"mission": header,
           "parameters": {"type": "object", "additionalProperties": {"$ref": "#/$defs/declaration"}},
           "subtrees": {"type": "object", "additionalProperties": subtree},
           "tree": {"$ref": "#/$defs/node"}}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "sk8o mission",
        "description": "A behaviour-tree mission for the SK8O robot. Generated by `sk8o schema`; "
                       "validate with `sk8o validate`.",
        "type": "object",
        "required": ["mission", "tree"],
        "additionalProperties": False,
        "properties": top,
        "$defs": defs,
    }


def mission_schema_text() -> str:
    """The schema as the stable JSON text committed to missions/mission.schema.json."""
    return json.dumps(mission_schema(), indent=2, ensure_ascii=False) + "\n"
