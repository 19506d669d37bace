"""The declarative parts of a mission file: its top-level keys, the `mission` header, the `parameters`
declarations and the `subtrees` definitions (their bodies are checked as nodes, executive.mission.nodes).

Every problem goes to the Report; a declaration with an error stays known as an INVALID binding, so
references to it do not add "unknown reference" noise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeGuard

from executive.mission.bindings import INVALID, Binding, Unbound, infer_type, normalise, unit_of
from executive.mission.errors import clip, nearest
from executive.mission.kinds import KINDS
from executive.mission.report import Report
from executive.mission.yamlsource import Pos, YMap, YScalar, YValue, plain
from skills.spec import PARAM_TYPES, SKILLS, UNIT_SUFFIXES, Param, SpecError, check_value

__all__ = ["TOP_KEYS", "HEADER_KEYS", "DECLARATION_KEYS", "SUBTREE_KEYS", "Header", "Subtree",
           "check_top_level", "read_header", "read_declarations", "read_subtrees"]

TOP_KEYS = ("mission", "parameters", "subtrees", "tree")
HEADER_KEYS = ("name", "description", "world")
DECLARATION_KEYS = ("type", "default", "unit", "min", "max", "doc", "choices")
SUBTREE_KEYS = ("description", "parameters", "tree")
_TOP_EXPECTED = "mission, parameters, subtrees, tree"


@dataclass(frozen=True)
class Header:
    """The `mission` header; `name` is None when there is no usable header (its error is reported).

    `world` and `world_pos` are the world as written and where, whenever it is a string.
    """

    name: str | None
    description: str = ""
    world: str | None = None
    world_pos: Pos | None = None


@dataclass
class Subtree:
    """A subtree definition: its parameters (bound to their defaults or Unbound) and its unchecked tree."""

    name: str
    params: dict[str, Binding]
    tree: YValue | None
    pos: Pos


def check_top_level(root: YValue, report: Report) -> TypeGuard[YMap]:
    """Whether the document is a mapping (reported when not); unknown top-level keys are reported."""
    if not isinstance(root, YMap):
        report.error(root.pos, "a mission file must be a mapping", expected=_TOP_EXPECTED)
        return False
    for key, pos, _ in root.items():
        if key not in TOP_KEYS:
            report.unknown_key(key, pos, "the mission file", TOP_KEYS)
    return True


def read_header(root: YMap, report: Report) -> Header:
    value = root.values.get("mission")
    if value is None:
        report.error(root.pos, "the mission has no 'mission' header", key="mission",
                     expected="mission: {name: ..., description: ...}")
        return Header(None)
    if not isinstance(value, YMap):
        report.error(value.pos, "'mission' must be a mapping", key="mission",
                     expected="name, description, world")
        return Header(None)
    for key, pos, _ in value.items():
        if key not in HEADER_KEYS:
            report.unknown_key(key, pos, "the mission header", HEADER_KEYS)
    texts: dict[str, str | None] = {}
    world_pos: Pos | None = None
    for key in HEADER_KEYS:
        item = value.values.get(key)
        if item is None or (isinstance(item, YScalar) and item.rejected):  # rejected: already reported
            texts[key] = None
        elif isinstance(item, YScalar) and isinstance(item.value, str):
            texts[key] = item.value
            if key == "world":
                world_pos = item.pos
        else:
            report.error(item.pos, f"mission {key} must be a string", key=key, expected="a string")
            texts[key] = None
    if texts["name"] is None and "name" not in value.values:
        report.error(value.pos, "the mission header has no 'name'", key="name", expected="name: a string")
        return Header(None, world=texts["world"], world_pos=world_pos)
    return Header(texts["name"] or "", texts["description"] or "", texts["world"], world_pos)


def read_declarations(value: YValue | None, where: str, need_default: bool, report: Report) -> dict[str, Binding]:
    """The parameters declared in `value` (the mission's `parameters`, or a subtree's), by name."""
    bindings: dict[str, Binding] = {}
    if value is None:
        return bindings
    if not isinstance(value, YMap):
        report.error(value.pos, f"'{where}' must be a mapping of parameter names to declarations",
                     expected="name: {type: float, default: 1.0} or name: value")
        return bindings
    reserved = set(SKILLS) | set(KINDS)
    for name, key_pos, decl in value.items():
        if not name.isidentifier():
            report.error(key_pos, f"parameter name '{name}' is not a valid name", key=name,
                         expected="letters, digits and underscores, not starting with a digit")
            continue
        if name in reserved or name == "name":
            what = "the node display name key" if name == "name" else "a node kind"
            report.error(key_pos, f"parameter name '{name}' is {what}; choose another name", key=name)
            continue
        binding = _declaration(name, key_pos, decl, need_default, report)
        # A failed declaration stays known, so references to it do not add "unknown reference" noise.
        bindings[name] = binding if binding is not None else Binding(None, INVALID, key_pos)
    return bindings


def _declaration(name: str, key_pos: Pos, decl: YValue, need_default: bool, report: Report) -> Binding | None:
    fields: dict[str, Any] = {}
    positions: dict[str, Pos] = {}
    if isinstance(decl, YMap) and set(decl.values) != {"x", "y"}:
        for key, pos, item in decl.items():
            if key not in DECLARATION_KEYS:
                report.unknown_key(key, pos, f"the declaration of parameter '{name}'", DECLARATION_KEYS)
                continue
            fields[key] = plain(item)
            positions[key] = item.pos
    else:  # short form: the value itself is the default
        fields["default"], positions["default"] = plain(decl), decl.pos
        if isinstance(fields["default"], str) and fields["default"].startswith("$"):
            report.error(decl.pos, f"parameter '{name}' cannot refer to another parameter", key=name)
            return None
    default = fields.get("default")
    type_name = fields.get("type")
    if type_name is None:
        type_name = infer_type(default, name) if default is not None else None
        if type_name is None:
            report.error(key_pos, f"parameter '{name}' needs a type or a default", key=name,
                         expected="type: one of " + ", ".join(PARAM_TYPES))
            return None
    elif type_name not in PARAM_TYPES:
        report.error(positions["type"], f"unknown parameter type '{type_name}'", key="type",
                     expected=", ".join(PARAM_TYPES), suggestion=nearest(str(type_name), PARAM_TYPES))
        return None
    if default is None and need_default:
        report.error(key_pos, f"parameter '{name}' has no default", key=name,
                     expected="default: a value (override it with --set)")
        return None
    unit = fields.get("unit", unit_of(name) if type_name not in ("point2", "points2") else "m")
    if not isinstance(unit, str):
        report.error(positions["unit"], f"'unit' of parameter '{name}' must be a string", key="unit",
                     expected=", ".join(UNIT_SUFFIXES))
        return None
    choices = fields.get("choices") or ()
    for key in ("min", "max"):
        bound = fields.get(key)
        if bound is not None and (isinstance(bound, bool) or not isinstance(bound, (int, float))):
            report.error(positions[key], f"'{key}' of parameter '{name}' must be a number", key=key)
            return None
    if not isinstance(choices, (list, tuple)) or not all(isinstance(c, str) for c in choices):
        report.error(positions.get("choices", key_pos), f"'choices' of parameter '{name}' must be a list "
                     "of strings", key="choices")
        return None
    doc = fields.get("doc", "")
    try:
        param = Param(name, type_name, unit=unit, default=None,
                      min=fields.get("min"), max=fields.get("max"),
                      required=default is None, doc=doc if isinstance(doc, str) else "",
                      choices=tuple(choices))
    except SpecError as exc:
        where = positions.get("unit", key_pos)
        report.error(where, f"invalid declaration of parameter '{name}': {exc}", key=name)
        return None
    if default is None:
        return Binding(param, Unbound(param), key_pos)
    problem = check_value(param, default)
    if problem:
        report.error(positions["default"], f"default of parameter '{name}': {clip(problem, 300)}", key=name,
                     expected=param.describe())
        return None
    return Binding(param, normalise(param, default), positions["default"])


def read_subtrees(value: YValue | None, report: Report) -> dict[str, Subtree]:
    """The subtree definitions under `subtrees`, by name (their trees are checked later, as nodes)."""
    subtrees: dict[str, Subtree] = {}
    if value is None:
        return subtrees
    if not isinstance(value, YMap):
        report.error(value.pos, "'subtrees' must be a mapping of subtree names to definitions",
                     expected="name: {parameters: {...}, tree: ...}")
        return subtrees
    for name, key_pos, body in value.items():
        if name in SKILLS or name in KINDS:
            report.error(key_pos, f"subtree name '{name}' is already a node kind; choose another name", key=name)
            continue
        if not name.isidentifier():
            report.error(key_pos, f"subtree name '{name}' is not a valid name", key=name)
            continue
        if not isinstance(body, YMap):
            report.error(body.pos, f"subtree '{name}' must be a mapping", expected=", ".join(SUBTREE_KEYS))
            continue
        for key, pos, _ in body.items():
            if key not in SUBTREE_KEYS:
                report.unknown_key(key, pos, f"subtree '{name}'", SUBTREE_KEYS)
        params = read_declarations(body.values.get("parameters"), f"subtrees.{name}.parameters",
                                   need_default=False, report=report)
        tree = body.values.get("tree")
        if tree is None:
            report.error(key_pos, f"subtree '{name}' has no 'tree'", key="tree")
        subtrees[name] = Subtree(name, params, tree, key_pos)
    return subtrees
