"""JSON Schema of scenario files: the structure's one authority, for editors and for the loader.

The loader (scenarios/loader.py) checks a file against it with jsonschema and turns each violation into
a positioned error; what a schema cannot say (the mission file exists and is valid, the world loads, a
regular expression compiles, a node can be killed) the loader checks after it. The shipped copy,
scenarios/scenario.schema.json, is written by `sk8o schema --scenario` and a test keeps it in sync.
"""

from __future__ import annotations

import json
from typing import Any

from sim.faults import NODES, ROUTED_TOPICS
from sim.world import TEXTURES

SCHEMA_ID = "https://sk8o.invalid/scenario.schema.json"

_NUMBER = {"type": "number"}
_POSITIVE = {"type": "number", "exclusiveMinimum": 0}
_NON_NEGATIVE = {"type": "number", "minimum": 0}
_POINT = {"description": "a point [x, y] in metres, in the event's frame",
          "type": "array", "items": _NUMBER, "minItems": 2, "maxItems": 2}
_FRAME = {"enum": ["map", "world"], "default": "map",
          "description": "map: the mission's frame (origin at the start pose, x forward); world: the world file's"}
_FOR = {**_POSITIVE, "description": "how long it lasts, sim seconds (default: to the end of the run)"}
_RANGE = {"description": "bounds: {min: A, max: B} (either may be left out), or a number for max",
          "anyOf": [_NON_NEGATIVE, {"type": "object", "additionalProperties": False, "minProperties": 1,
                                    "properties": {"min": _NUMBER, "max": _NUMBER}}]}
_COUNT_RANGE = {"description": "bounds: {min: A, max: B}, or an integer for max",
                "anyOf": [{"type": "integer", "minimum": 0},
                          {"type": "object", "additionalProperties": False, "minProperties": 1,
                           "properties": {"min": {"type": "integer", "minimum": 0},
                                          "max": {"type": "integer", "minimum": 0}}}]}
_COMPARISON = {"type": "object", "additionalProperties": False, "minProperties": 1,
               "properties": {op: _NUMBER for op in ("lt", "le", "gt", "ge")}
               | {"eq": {}, "ne": {}, "matches": {"type": "string"}}}
_MATCH = {"description": "a message on TOPIC whose fields match WHERE (enum names as text; a comparison "
                         "{lt|le|gt|ge|eq|ne|matches: V}; a list field matches when any element does)",
          "type": "object", "additionalProperties": False, "required": ["topic"],
          "properties": {"topic": {"type": "string", "minLength": 1},
                         "where": {"type": "object"},
                         "while": {"description": "only while the latest message on another topic matches",
                                   "type": "object", "additionalProperties": False, "required": ["topic"],
                                   "properties": {"topic": {"type": "string"}, "where": {"type": "object"}}},
                         "count": _COUNT_RANGE}}

_WORLD = {"description": "a shipped world's name, a path (relative to this file), or a generated world",
          "anyOf": [{"type": "string", "minLength": 1},
                    {"type": "object", "additionalProperties": False, "required": ["generate"],
                     "properties": {"generate": {"enum": ["office", "warehouse", "maze"]},
                                    "seed": {"type": "integer", "minimum": 0}}}]}

_TRIGGER = {
    "description": "when the event fires (all given conditions at once; nothing: at the start); once",
    "type": "object", "additionalProperties": False,
    "properties": {
        "at_s": {**_NON_NEGATIVE, "description": "at this sim time"},
        "near": {"description": "the robot's true position within radius_m of the point",
                 "type": "object", "additionalProperties": False, "required": ["point", "radius_m"],
                 "properties": {"point": _POINT, "radius_m": _POSITIVE, "frame": _FRAME}},
        "mission_state": {"enum": ["idle", "running", "paused", "succeeded", "failed", "aborted"]},
        "skill_active": {"type": "string", "minLength": 1,
                         "description": "a skill (or node name) is the mission's active one"},
        "message": _MATCH,
        "after_s": {**_NON_NEGATIVE, "description": "fire this long after the conditions first hold"},
    },
}

_BOX = {"type": "object", "additionalProperties": False, "required": ["name", "centre", "size", "height_m"],
        "properties": {"name": {"type": "string", "minLength": 1}, "centre": _POINT,
                       "size": {**_POINT, "description": "[x, y] extent in metres"},
                       "height_m": _POSITIVE, "z_min_m": _NON_NEGATIVE, "yaw_deg": _NUMBER,
                       "texture": {"enum": list(TEXTURES)}, "frame": _FRAME}}
_CYLINDER = {"type": "object", "additionalProperties": False, "required": ["name", "centre", "radius_m", "height_m"],
             "properties": {"name": {"type": "string", "minLength": 1}, "centre": _POINT, "radius_m": _POSITIVE,
                            "height_m": _POSITIVE, "z_min_m": _NON_NEGATIVE, "texture": {"enum": list(TEXTURES)},
                            "frame": _FRAME}}
_ACTOR = {"description": "a person walking a path at a speed (rendered in colour and depth, with collision)",
          "type": "object", "additionalProperties": False, "required": ["name", "path", "speed_mps"],
          "properties": {"name": {"type": "string", "minLength": 1},
                         "path": {"type": "array", "items": _POINT, "minItems": 2},
                         "speed_mps": {**_POSITIVE, "maximum": 3.0}, "radius_m": _POSITIVE, "height_m": _POSITIVE,
                         "mode": {"enum": ["once", "loop", "back_and_forth"], "default": "once"},
                         "frame": _FRAME}}

_ACTIONS: dict[str, Any] = {
    "spawn_box": _BOX,
    "spawn_cylinder": _CYLINDER,
    "actor": _ACTOR,
    "move": {"type": "object", "additionalProperties": False, "required": ["name", "to"],
             "properties": {"name": {"type": "string"}, "to": _POINT, "yaw_deg": _NUMBER, "frame": _FRAME}},
    "remove": {"type": "object", "additionalProperties": False, "required": ["name"],
               "properties": {"name": {"type": "string"}}},
    "cover_camera": {"type": "object", "additionalProperties": False, "required": ["for_s"],
                     "properties": {"for_s": _POSITIVE}},
    "kill_node": {"description": "the node stops; with restart_after_s it comes back with its state lost",
                  "type": "object", "additionalProperties": False, "required": ["node"],
                  "properties": {"node": {"enum": list(NODES)}, "restart_after_s": _POSITIVE}},
    "restart_node": {"type": "object", "additionalProperties": False, "required": ["node"],
                     "properties": {"node": {"enum": list(NODES)}}},
    "drop_topic": {"type": "object", "additionalProperties": False, "required": ["topic"],
                   "properties": {"topic": {"enum": list(ROUTED_TOPICS)}, "for_s": _FOR}},
    "delay_topic": {"type": "object", "additionalProperties": False, "required": ["topic", "by_s"],
                    "properties": {"topic": {"enum": list(ROUTED_TOPICS)}, "by_s": {**_POSITIVE, "maximum": 10},
                                   "for_s": _FOR}},
    "skew_clock": {"type": "object", "additionalProperties": False, "required": ["node", "by_s"],
                   "properties": {"node": {"enum": list(NODES)}, "by_s": {"type": "number", "minimum": -10,
                                                                          "maximum": 10},
                                  "for_s": _FOR}},
    "operator": {"description": "an operator command, as `sk8o mission` sends it",
                 "type": "object", "additionalProperties": False, "required": ["action"],
                 "properties": {"action": {"enum": ["start", "pause", "resume", "abort", "set_goal"]},
                                "goal": _POINT, "reason": {"type": "string"}}},
}

_EVENT = {"type": "object", "additionalProperties": False, "required": ["do"],
          "properties": {"name": {"type": "string"}, "when": _TRIGGER,
                         "do": {"description": "one action", "type": "object", "minProperties": 1,
                                "maxProperties": 1, "additionalProperties": False, "properties": _ACTIONS}}}

_EXPECT = {
    "description": "what the run must show; contact with anything is always a failure",
    "type": "object", "additionalProperties": False,
    "properties": {
        "result": {"enum": ["succeeded", "failed", "aborted"], "default": "succeeded"},
        "reason": {"type": "string", "description": "a regular expression the final reason must contain"},
        "sim_time_s": _RANGE, "wall_time_s": _RANGE,
        "min_clearance_m": {**_NUMBER, "description": "closest the footprint may come to any obstacle"},
        "safety_ok": {"type": "boolean", "default": True,
                      "description": "the safety audit of the recording is clean (sk8o check)"},
        "replans": _COUNT_RANGE, "tracking_lost_s": _RANGE, "paused_s": _RANGE,
        "distance_to_goal_m": _RANGE, "path_length_m": _RANGE,
        "topics": {"type": "object", "additionalProperties": False,
                   "properties": {"present": {"type": "array", "items": {"type": "string"}},
                                  "absent": {"type": "array", "items": {"type": "string"}}}},
        "messages": {"type": "array", "items": _MATCH},
        "sequence": {"description": "messages that must happen in this order", "type": "array", "items": _MATCH,
                     "minItems": 2},
    },
}

_VARY = {
    "description": "variations: every combination of the lists given is one run",
    "type": "object", "additionalProperties": False, "minProperties": 1,
    "properties": {
        "seed": {"anyOf": [{"type": "array", "items": {"type": "integer", "minimum": 0}, "minItems": 1},
                           {"type": "object", "additionalProperties": False, "required": ["count"],
                            "properties": {"count": {"type": "integer", "minimum": 1, "maximum": 10000},
                                           "from": {"type": "integer", "minimum": 0}}}]},
        "parameters": {"type": "object", "minProperties": 1,
                       "additionalProperties": {"type": "array", "minItems": 1}},
        "world": {"anyOf": [{"type": "array", "items": _WORLD, "minItems": 1},
                            {"type": "object", "additionalProperties": False, "required": ["generate", "count"],
                             "properties": {"generate": {"enum": ["office", "warehouse", "maze"]},
                                            "count": {"type": "integer", "minimum": 1, "maximum": 10000},
                                            "seed": {"type": "integer", "minimum": 0}}}]},
    },
}

_RUN = {"description": "how the run is simulated", "type": "object", "additionalProperties": False,
        "properties": {"seed": {"type": "integer", "minimum": 0},
                       "resolution": {"type": "string", "pattern": "^[0-9]+x[0-9]+$"},
                       "pose_source": {"enum": ["slam", "truth"]},
                       "max_sim_s": {**_POSITIVE, "maximum": 3600},
                       "record_camera_every": {"type": "integer", "minimum": 0}}}


def scenario_schema() -> dict[str, Any]:
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "sk8o scenario",
        "description": "A mission in a world, with events during the run, expectations and variations.",
        "type": "object",
        "additionalProperties": False,
        "required": ["scenario", "mission"],
        "properties": {
            "scenario": {"type": "object", "additionalProperties": False, "required": ["name"],
                         "properties": {"name": {"type": "string", "pattern": "^[A-Za-z0-9_.-]+$"},
                                        "description": {"type": "string"},
                                        "tags": {"type": "array", "items": {"type": "string"}}}},
            "mission": {"description": "a mission file (relative to this file) or a whole mission inline",
                        "anyOf": [{"type": "string", "minLength": 1}, {"type": "object"}]},
            "world": _WORLD,
            "parameters": {"description": "mission parameter values (as --set)", "type": "object"},
            "goals_from_world": {"description": "point parameters set from the world's named goals (map frame), "
                                               "e.g. {goal: goal0}",
                                 "type": "object", "additionalProperties": {"type": "string"}},
            "run": _RUN,
            "events": {"type": "array", "items": _EVENT},
            "expect": _EXPECT,
            "vary": _VARY,
        },
    }


def scenario_schema_text() -> str:
    return json.dumps(scenario_schema(), indent=2) + "\n"
