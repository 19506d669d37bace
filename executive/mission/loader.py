"""Load a mission file into a validated NodeSpec tree, collecting every error of the file in one pass.

Order of work: read YAML safely with positions, read the header and the parameter declarations, apply
`--set` overrides, check every subtree definition once, then build the tree, expanding subtree calls with
their arguments and substituting `$references`. Nothing raises until the end: `load_mission` raises one
MissionErrors with all problems sorted by position; `validate_text` returns them.

Subtree calls multiply: two calls per level make a million nodes in 20 levels. So nodes and list values are
counted as they are built, and the first one past a bound of executive.mission.limits stops the load with a
single error at the call (or value) that crossed it; nothing past the bound is built. `validate_file` also
checks the world the mission names (executive.mission.worlds).
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import skills.catalogue  # noqa: F401  (registers the skills)
from executive.mission.errors import MissionError, MissionErrors, clip, listing, nearest
from executive.mission.kinds import KINDS, KindSpec
from executive.mission.limits import (MAX_CHECKED_NODES, MAX_ERRORS, MAX_FILE_BYTES, MAX_TREE_DEPTH,
                                      MAX_TREE_NODES, MAX_TREE_VALUES, FileTooBig, NotARegularFile, kib,
                                      read_bounded)
from executive.mission.model import Mission, NodeSpec
from executive.mission.overrides import Override, parse_override
from executive.mission.yamlsource import Pos, YMap, YScalar, YSeq, YValue, plain, read_yaml, too_many_errors
from skills.spec import PARAM_TYPES, SKILLS, UNIT_SUFFIXES, Param, SkillSpec, SpecError, check_value

__all__ = ["load_mission", "load_mission_text", "read_mission_file", "validate_file", "validate_text",
           "TOP_KEYS"]

TOP_KEYS = ("mission", "parameters", "subtrees", "tree")
HEADER_KEYS = ("name", "description", "world")
DECLARATION_KEYS = ("type", "default", "unit", "min", "max", "doc", "choices")
SUBTREE_KEYS = ("description", "parameters", "tree")
_REFERENCE = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)((?:\.[A-Za-z0-9_]+)*)$")
_SUFFIX_TO_UNIT = {suffix: unit for unit, suffix in UNIT_SUFFIXES.items()}
_INVALID = object()
_TOP_EXPECTED = "mission, parameters, subtrees, tree"


@dataclass(frozen=True)
class Unbound:
    """A subtree parameter without a value while its definition is checked on its own."""

    param: Param


@dataclass
class _Binding:
    """A parameter in scope; param None and value _INVALID when its declaration had an error."""

    param: Param | None
    value: Any
    pos: Pos


@dataclass
class _Subtree:
    name: str
    params: dict[str, _Binding]
    tree: YValue | None
    pos: Pos


class _Refused(Exception):
    """A bound of the expanded tree was crossed: the load stops with this one error."""

    def __init__(self, error: MissionError) -> None:
        super().__init__(str(error))
        self.error = error


class _TooManyErrors(Exception):
    """MAX_ERRORS different errors are recorded; `pos` is where the next one was found."""

    def __init__(self, pos: Pos) -> None:
        super().__init__(f"too many errors at {pos}")
        self.pos = pos


def _items(value: Any, limit: int) -> int:
    """How many items the lists and mappings in `value` hold, counting at most just past `limit`."""
    count = 0
    stack = [value]
    while stack and count <= limit:
        item = stack.pop()
        if isinstance(item, Mapping):
            count += len(item)
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            count += len(item)
            stack.extend(item)
    return count


def _contains_unbound(value: Any) -> bool:
    if isinstance(value, Unbound):
        return True
    if isinstance(value, Mapping):
        return any(_contains_unbound(item) for item in value.values())
    if isinstance(value, (list, tuple)):
        return any(_contains_unbound(item) for item in value)
    return False


def _normalise(param: Param, value: Any) -> Any:
    """Points become {"x": float, "y": float}; ints given for float parameters become floats."""
    if param.type == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if param.type == "point2":
        return _point(value)
    if param.type == "points2":
        return [_point(item) for item in value]
    return value


def _point(value: Any) -> dict[str, float]:
    if isinstance(value, Mapping):
        return {"x": float(value["x"]), "y": float(value["y"])}
    return {"x": float(value[0]), "y": float(value[1])}


def _infer_type(value: Any, name: str) -> str | None:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "float" if _unit_of(name) else "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "str"
    if isinstance(value, Mapping):
        return "point2"
    if isinstance(value, list):
        is_pair = len(value) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        return "point2" if is_pair else "points2"
    return None


def _unit_of(name: str) -> str:
    for suffix, unit in _SUFFIX_TO_UNIT.items():
        if name.endswith(suffix) and len(name) > len(suffix):
            return unit
    return ""


class _Checker:
    def __init__(self, file: str) -> None:
        self.file = file
        self.errors: list[MissionError] = []
        self.subtrees: dict[str, _Subtree] = {}
        self.globals: dict[str, _Binding] = {}
        self.world: tuple[str, Pos] | None = None  # the header's world and where it is written
        self.places: set[tuple[str, int, int, str | None]] = set()  # where errors are, as _unique sees them
        self.expanding = "the tree"  # what is being built: the tree, or a subtree checked on its own
        self.calls: list[tuple[str, Pos]] = []  # the subtree calls being expanded, innermost last
        self.built = 0  # nodes of the current expansion
        self.depth = 0  # nodes from the root of the current expansion down to the one being built
        self.built_total = 0  # nodes built in all
        self.values_total = 0  # list and mapping items in parameter values, in all

    # -- reporting ---------------------------------------------------------------------------------
    def adopt(self, errors: Sequence[MissionError]) -> None:
        """Errors found before checking (reading the YAML) count towards MAX_ERRORS too."""
        self.errors.extend(errors)
        self.places.update((e.file, e.line, e.column, e.key) for e in errors)

    def error(self, pos: Pos, message: str, *, key: str | None = None, expected: str | None = None,
              suggestion: str | None = None) -> None:
        place = (pos.file, pos.line, pos.column, key)
        if place not in self.places and len(self.places) >= MAX_ERRORS:
            raise _TooManyErrors(pos)
        self.places.add(place)
        self.errors.append(MissionError(pos.file, pos.line, pos.column, message, key=key,
                                        expected=expected, suggestion=suggestion))

    def unknown_key(self, key: str, pos: Pos, where: str, valid: Sequence[str]) -> None:
        self.error(pos, f"unknown key '{clip(key)}' in {where}", key=key,
                   expected=listing(valid) if valid else "no keys", suggestion=nearest(key, valid))

    # -- bounds ------------------------------------------------------------------------------------
    def start_expansion(self, what: str) -> None:
        self.expanding = what
        self.built = 0

    def count_node(self, pos: Pos) -> None:
        """One more node built; past MAX_TREE_NODES (or MAX_CHECKED_NODES in all) the load stops here."""
        self.built += 1
        self.built_total += 1
        if self.built <= MAX_TREE_NODES and self.built_total <= MAX_CHECKED_NODES \
                and self.depth <= MAX_TREE_DEPTH:
            return
        at = f" at this call of subtree '{self.calls[-1][0]}'" if self.calls else ""
        where = self.calls[-1][1] if self.calls else pos
        if self.depth > MAX_TREE_DEPTH:  # a chain of subtrees; deeper would reach Python's recursion limit
            message = f"{self.expanding} nests more than {MAX_TREE_DEPTH} nodes deep{at}"
        elif self.built > MAX_TREE_NODES:
            message = (f"{self.expanding} expands to more than {MAX_TREE_NODES} nodes{at}"
                       + (" (every call copies the subtree's whole tree)" if at else ""))
        else:
            message = (f"checking the subtrees builds more than {MAX_CHECKED_NODES} nodes in all{at} "
                       "(each subtree is checked on its own and again at every call)")
        raise _Refused(MissionError(where.file, where.line, where.column, message))

    def count_values(self, count: int, pos: Pos, what: str) -> None:
        """More list or mapping items copied into parameter values; past MAX_TREE_VALUES the load stops."""
        self.values_total += count
        if self.values_total > MAX_TREE_VALUES:
            raise _Refused(MissionError(pos.file, pos.line, pos.column,
                                        f"the tree's parameters hold more than {MAX_TREE_VALUES} list and point "
                                        f"values at {what} (every use copies the whole value)"))

    # -- document ----------------------------------------------------------------------------------
    def document(self, root: YValue, overrides: Sequence[Override]) -> Mission | None:
        if not isinstance(root, YMap):
            self.error(root.pos, "a mission file must be a mapping", expected=_TOP_EXPECTED)
            return None
        for key, pos, _ in root.items():
            if key not in TOP_KEYS:
                self.unknown_key(key, pos, "the mission file", TOP_KEYS)
        header = self.header(root)
        self.globals = self.declarations(root.values.get("parameters"), "parameters", need_default=True)
        for override in overrides:
            self.apply_override(override)
        self.read_subtrees(root.values.get("subtrees"))
        for subtree in self.subtrees.values():
            self.check_subtree_definition(subtree)
        tree_value = root.values.get("tree")
        if tree_value is None:
            self.error(root.pos, "the mission has no 'tree'", key="tree",
                       expected="tree: a node, e.g. a sequence of skills")
            return None
        scope = dict(self.globals)
        self.start_expansion("the tree")
        tree = self.node(tree_value, scope, ())
        if tree is None or header is None:
            return None
        name, description, world = header
        parameters = {key: binding.value for key, binding in self.globals.items() if binding.param}
        line, column = (self.world[1].line, self.world[1].column) if self.world else (0, 0)
        return Mission(name=name, description=description, world=world, parameters=parameters, tree=tree,
                       file=self.file, subtrees=tuple(self.subtrees), world_line=line, world_column=column)

    def header(self, root: YMap) -> tuple[str, str, str | None] | None:
        value = root.values.get("mission")
        if value is None:
            self.error(root.pos, "the mission has no 'mission' header", key="mission",
                       expected="mission: {name: ..., description: ...}")
            return None
        if not isinstance(value, YMap):
            self.error(value.pos, "'mission' must be a mapping", key="mission",
                       expected="name, description, world")
            return None
        for key, pos, _ in value.items():
            if key not in HEADER_KEYS:
                self.unknown_key(key, pos, "the mission header", HEADER_KEYS)
        texts: dict[str, str | None] = {}
        for key in HEADER_KEYS:
            item = value.values.get(key)
            if item is None or (isinstance(item, YScalar) and item.rejected):  # rejected: already reported
                texts[key] = None
            elif isinstance(item, YScalar) and isinstance(item.value, str):
                texts[key] = item.value
                if key == "world":
                    self.world = (item.value, item.pos)
            else:
                self.error(item.pos, f"mission {key} must be a string", key=key, expected="a string")
                texts[key] = None
        if texts["name"] is None and "name" not in value.values:
            self.error(value.pos, "the mission header has no 'name'", key="name", expected="name: a string")
            return None
        return texts["name"] or "", texts["description"] or "", texts["world"]

    # -- parameter declarations ----------------------------------------------------------------------
    def declarations(self, value: YValue | None, where: str, need_default: bool) -> dict[str, _Binding]:
        bindings: dict[str, _Binding] = {}
        if value is None:
            return bindings
        if not isinstance(value, YMap):
            self.error(value.pos, f"'{where}' must be a mapping of parameter names to declarations",
                       expected="name: {type: float, default: 1.0} or name: value")
            return bindings
        reserved = set(SKILLS) | set(KINDS)
        for name, key_pos, decl in value.items():
            if not name.isidentifier():
                self.error(key_pos, f"parameter name '{name}' is not a valid name", key=name,
                           expected="letters, digits and underscores, not starting with a digit")
                continue
            if name in reserved or name == "name":
                what = "the node display name key" if name == "name" else "a node kind"
                self.error(key_pos, f"parameter name '{name}' is {what}; choose another name", key=name)
                continue
            binding = self.declaration(name, key_pos, decl, need_default)
            # A failed declaration stays known, so references to it do not add "unknown reference" noise.
            bindings[name] = binding if binding is not None else _Binding(None, _INVALID, key_pos)
        return bindings

    def declaration(self, name: str, key_pos: Pos, decl: YValue, need_default: bool) -> _Binding | None:
        fields: dict[str, Any] = {}
        positions: dict[str, Pos] = {}
        if isinstance(decl, YMap) and set(decl.values) != {"x", "y"}:
            for key, pos, item in decl.items():
                if key not in DECLARATION_KEYS:
                    self.unknown_key(key, pos, f"the declaration of parameter '{name}'", DECLARATION_KEYS)
                    continue
                fields[key] = plain(item)
                positions[key] = item.pos
        else:  # short form: the value itself is the default
            fields["default"], positions["default"] = plain(decl), decl.pos
            if isinstance(fields["default"], str) and fields["default"].startswith("$"):
                self.error(decl.pos, f"parameter '{name}' cannot refer to another parameter", key=name)
                return None
        default = fields.get("default")
        type_name = fields.get("type")
        if type_name is None:
            type_name = _infer_type(default, name) if default is not None else None
            if type_name is None:
                self.error(key_pos, f"parameter '{name}' needs a type or a default", key=name,
                           expected="type: one of " + ", ".join(PARAM_TYPES))
                return None
        elif type_name not in PARAM_TYPES:
            self.error(positions["type"], f"unknown parameter type '{type_name}'", key="type",
                       expected=", ".join(PARAM_TYPES), suggestion=nearest(str(type_name), PARAM_TYPES))
            return None
        if default is None and need_default:
            self.error(key_pos, f"parameter '{name}' has no default", key=name,
                       expected="default: a value (override it with --set)")
            return None
        unit = fields.get("unit", _unit_of(name) if type_name not in ("point2", "points2") else "m")
        if not isinstance(unit, str):
            self.error(positions["unit"], f"'unit' of parameter '{name}' must be a string", key="unit",
                       expected=", ".join(UNIT_SUFFIXES))
            return None
        choices = fields.get("choices") or ()
        for key in ("min", "max"):
            bound = fields.get(key)
            if bound is not None and (isinstance(bound, bool) or not isinstance(bound, (int, float))):
                self.error(positions[key], f"'{key}' of parameter '{name}' must be a number", key=key)
                return None
        if not isinstance(choices, (list, tuple)) or not all(isinstance(c, str) for c in choices):
            self.error(positions.get("choices", key_pos), f"'choices' of parameter '{name}' must be a list "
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
            self.error(where, f"invalid declaration of parameter '{name}': {exc}", key=name)
            return None
        if default is None:
            return _Binding(param, Unbound(param), key_pos)
        problem = check_value(param, default)
        if problem:
            self.error(positions["default"], f"default of parameter '{name}': {clip(problem, 300)}", key=name,
                       expected=param.describe())
            return None
        return _Binding(param, _normalise(param, default), positions["default"])

    def apply_override(self, override: Override) -> None:
        pos = Pos(override.source, 1, 1)
        if override.problem:
            self.error(pos, override.problem, expected="--set name=value or --set name.field=value")
            return
        binding = self.globals.get(override.path[0])
        if binding is not None and binding.param is None:
            return  # its declaration error is already reported
        if binding is None:
            self.error(pos, f"--set {override.text}: the mission has no parameter '{override.path[0]}'",
                       key=override.path[0], expected=listing(self.globals) or "no parameters",
                       suggestion=nearest(override.path[0], self.globals))
            return
        value = copy.deepcopy(binding.value)
        if len(override.path) == 1:
            value = override.value
        else:
            target = value
            for index, part in enumerate(override.path[1:]):
                last = index == len(override.path) - 2
                try:
                    key: Any = int(part) if isinstance(target, list) else part
                    if isinstance(target, list) and not 0 <= key < len(target):
                        raise KeyError(part)
                    if isinstance(target, dict) and key not in target:
                        raise KeyError(part)
                    if not isinstance(target, (list, dict)):
                        raise KeyError(part)
                    if last:
                        target[key] = override.value
                    else:
                        target = target[key]
                except (KeyError, ValueError):
                    self.error(pos, f"--set {override.text}: parameter '{override.path[0]}' "
                               f"({binding.param.type}) has no field '{part}'", key=override.text)
                    return
        problem = check_value(binding.param, value)
        if problem:
            self.error(pos, f"--set {override.text}: {clip(problem, 300)}", key=override.path[0],
                       expected=binding.param.describe())
            return
        self.globals[override.path[0]] = _Binding(binding.param, _normalise(binding.param, value), pos)

    # -- subtrees ----------------------------------------------------------------------------------
    def read_subtrees(self, value: YValue | None) -> None:
        if value is None:
            return
        if not isinstance(value, YMap):
            self.error(value.pos, "'subtrees' must be a mapping of subtree names to definitions",
                       expected="name: {parameters: {...}, tree: ...}")
            return
        for name, key_pos, body in value.items():
            if name in SKILLS or name in KINDS:
                self.error(key_pos, f"subtree name '{name}' is already a node kind; choose another name",
                           key=name)
                continue
            if not name.isidentifier():
                self.error(key_pos, f"subtree name '{name}' is not a valid name", key=name)
                continue
            if not isinstance(body, YMap):
                self.error(body.pos, f"subtree '{name}' must be a mapping", expected=", ".join(SUBTREE_KEYS))
                continue
            for key, pos, _ in body.items():
                if key not in SUBTREE_KEYS:
                    self.unknown_key(key, pos, f"subtree '{name}'", SUBTREE_KEYS)
            params = self.declarations(body.values.get("parameters"), f"subtrees.{name}.parameters",
                                       need_default=False)
            tree = body.values.get("tree")
            if tree is None:
                self.error(key_pos, f"subtree '{name}' has no 'tree'", key="tree")
            self.subtrees[name] = _Subtree(name, params, tree, key_pos)

    def check_subtree_definition(self, subtree: _Subtree) -> None:
        if subtree.tree is None:
            return
        scope = dict(self.globals)
        scope.update(subtree.params)
        self.start_expansion(f"subtree '{subtree.name}'")
        self.node(subtree.tree, scope, (subtree.name,))

    # -- references --------------------------------------------------------------------------------
    def resolve(self, value: YValue, scope: Mapping[str, _Binding]) -> Any:
        """The plain value with every `$name` / `$name.field` substituted; _INVALID after an error."""
        if isinstance(value, YSeq):
            self.count_values(len(value.items), value.pos, "this list")
            items = [self.resolve(item, scope) for item in value.items]
            return _INVALID if any(item is _INVALID for item in items) else items
        if isinstance(value, YMap):
            self.count_values(len(value.order), value.pos, "this mapping")
            result = {key: self.resolve(item, scope) for key, _, item in value.items()}
            return _INVALID if any(item is _INVALID for item in result.values()) else result
        if value.rejected:
            return _INVALID
        raw = value.value
        if not isinstance(raw, str) or not raw.startswith("$"):
            return raw
        if raw.startswith("$$"):
            return raw[1:]
        match = _REFERENCE.match(raw)
        if match is None:
            self.error(value.pos, f"malformed reference '{raw}'",
                       expected="$name or $name.field (write $$ for a literal $)")
            return _INVALID
        name, fields = match.group(1), [part for part in match.group(2).split(".") if part]
        binding = scope.get(name)
        if binding is None:
            near = nearest(name, scope)
            self.error(value.pos, f"unknown reference '${clip(name)}'", key=raw,
                       expected=listing(scope, prefix="$") or "no parameters are declared",
                       suggestion="$" + near if near else None)
            return _INVALID
        current = binding.value
        if current is _INVALID:
            return _INVALID  # the declaration's error is already reported
        for part in fields:
            if isinstance(current, Unbound):
                kind = current.param.type
                if kind == "point2" and part in ("x", "y"):
                    current = Unbound(Param(f"{name}.{part}", "float"))
                    continue
                if kind == "points2" and part.isdigit():
                    current = Unbound(Param(f"{name}.{part}", "point2"))
                    continue
                current = None
            elif isinstance(current, dict) and part in current:
                current = current[part]
                continue
            elif isinstance(current, list) and part.isdigit() and int(part) < len(current):
                current = current[int(part)]
                continue
            else:
                current = None
            self.error(value.pos, f"reference '{clip(raw)}': parameter '{name}' has no field '{clip(part)}'",
                       key=raw)
            return _INVALID
        if isinstance(current, (Mapping, list, tuple)):
            self.count_values(_items(current, MAX_TREE_VALUES), value.pos, f"this use of {clip(raw)}")
        return current

    # -- tree nodes --------------------------------------------------------------------------------
    def all_kinds(self) -> list[str]:
        return [*KINDS, *SKILLS, *self.subtrees]

    def node(self, value: YValue, scope: Mapping[str, _Binding], stack: tuple[str, ...]) -> NodeSpec | None:
        """The node built from `value`, counted against the bounds on size and depth (None after an error)."""
        self.depth += 1
        try:
            self.count_node(value.pos)
            return self.build(value, scope, stack)
        finally:
            self.depth -= 1

    def build(self, value: YValue, scope: Mapping[str, _Binding], stack: tuple[str, ...]) -> NodeSpec | None:
        if isinstance(value, YScalar) and isinstance(value.value, str):
            kind, body, pos = value.value, None, value.pos
        elif isinstance(value, YMap) and len(value.order) == 1:
            kind = value.order[0]
            body, pos = value.values[kind], value.keys[kind]
        elif isinstance(value, YMap):
            kinds = set(self.all_kinds())
            known = [key for key in value.order if key in kinds]
            hint = (f"; '{known[0]}' looks like a node kind, so the other keys may need to be indented "
                    "under it") if known and value.order else ""
            got = listing(clip(key) for key in value.order) if value.order else "an empty mapping"
            self.error(value.pos, f"a tree node is a mapping with exactly one key, the node kind; got {got}"
                       f"{hint}", expected="e.g. 'follow_carrot: {max_speed_mps: 0.2}'")
            return None
        else:
            got = "a list" if isinstance(value, YSeq) else repr(value.value)
            self.error(value.pos, f"expected a tree node, got {got}",
                       expected="a skill, composite, decorator or subtree name, e.g. 'sequence: [...]'")
            return None
        if isinstance(body, YScalar) and body.rejected:
            return None  # its error is already reported
        if kind in KINDS:
            return self.builtin(KINDS[kind], body, pos, scope, stack)
        if kind in SKILLS:
            return self.skill(SKILLS[kind], body, pos, scope)
        if kind in self.subtrees:
            return self.subtree_call(self.subtrees[kind], body, pos, scope, stack)
        self.error(pos, f"unknown node kind '{clip(kind)}'", key=kind,
                   expected="a skill (" + ", ".join(SKILLS) + "), a composite or decorator ("
                   + ", ".join(KINDS) + ")" + (", or a subtree (" + listing(self.subtrees) + ")"
                                               if self.subtrees else ""),
                   suggestion=nearest(kind, self.all_kinds()))
        return None

    def display_name(self, body: YValue | None, default: str) -> str:
        if isinstance(body, YMap) and "name" in body.values:
            item = body.values["name"]
            if isinstance(item, YScalar) and isinstance(item.value, str) and item.value.strip():
                return item.value
            if isinstance(item, YScalar) and item.rejected:
                return default  # its error is already reported
            self.error(item.pos, "a node's 'name' must be a non-empty string", key="name")
        return default

    def params(self, owner: str, specs: Sequence[Param], body: YMap | None, pos: Pos,
               scope: Mapping[str, _Binding], slots: Sequence[str] = ()) -> dict[str, Any] | None:
        """Check a node's parameters; returns resolved values with defaults, or None after an error."""
        ok = True
        values: dict[str, Any] = {}
        by_name = {param.name: param for param in specs}
        given = body.items() if body is not None else []
        for key, key_pos, item in given:
            if key == "name" or key in slots:
                continue
            param = by_name.get(key)
            if param is None:
                self.unknown_param(owner, key, key_pos, specs, slots)
                ok = False
                continue
            resolved = self.resolve(item, scope)
            if resolved is _INVALID:
                ok = False
                continue
            if not self.value_ok(owner, param, resolved, item):
                ok = False
                continue
            values[key] = resolved if _contains_unbound(resolved) else _normalise(param, resolved)
        for param in specs:
            if param.name in values or (body is not None and param.name in body.values):
                continue
            if param.required:
                self.error(pos, f"{owner} is missing the required parameter '{param.name}'", key=param.name,
                           expected=f"{param.name}: {param.describe()}")
                ok = False
            elif param.default is not None:
                values[param.name] = param.default
        if not ok:
            return None
        return {param.name: values[param.name] for param in specs if param.name in values}

    def unknown_param(self, owner: str, key: str, pos: Pos, specs: Sequence[Param],
                      slots: Sequence[str]) -> None:
        names = [param.name for param in specs]
        valid = [*names, "name", *slots]
        stem_match = [param for param in specs if param.unit and param.stem != param.name
                      and (key == param.stem or key.rsplit("_", 1)[0] == param.stem)]
        if stem_match:
            param = stem_match[0]
            suffix = key[len(param.stem) + 1:]
            unit = _SUFFIX_TO_UNIT.get("_" + suffix, "")
            said = f" in {unit}" if unit else f" in '{suffix}'" if suffix else " without a unit"
            self.error(pos, f"wrong unit: '{key}' gives {param.stem}{said}, but {owner} takes it in "
                       f"{param.unit} as '{param.name}'", key=key,
                       expected=f"{param.name}: {param.describe()}", suggestion=param.name)
            return
        self.unknown_key(key, pos, owner, valid)

    def value_ok(self, owner: str, param: Param, value: Any, item: YValue) -> bool:
        source = ""
        if isinstance(item, YScalar) and isinstance(item.value, str) and item.value.startswith("$"):
            source = f" ({item.value} = {_show(value)})"
        if isinstance(value, Unbound):
            declared, wanted = value.param.type, param.type
            if declared == wanted or (declared == "int" and wanted == "float"):
                return True
            self.error(item.pos, f"{owner} parameter '{param.name}': {item.value} is a {declared}, "
                       f"expected {wanted}", key=param.name, expected=param.describe())
            return False
        if _contains_unbound(value):
            return True
        problem = check_value(param, value)
        if problem:
            self.error(item.pos, f"{owner} parameter '{param.name}': {clip(problem, 300)}{source}", key=param.name,
                       expected=param.describe())
            return False
        return True

    def skill(self, spec: SkillSpec, body: YValue | None, pos: Pos,
              scope: Mapping[str, _Binding]) -> NodeSpec | None:
        owner = f"skill {spec.name}"
        if body is not None and not isinstance(body, YMap):
            if isinstance(body, YScalar) and body.value is None:
                body = None
            else:
                self.error(body.pos, f"the parameters of {owner} must be a mapping", key=spec.name,
                           expected=", ".join(p.name for p in spec.params) or "no parameters ({})")
                return None
        name = self.display_name(body, spec.name)
        values = self.params(owner, spec.params, body, pos, scope)
        if values is None:
            return None
        if spec.check is not None and not _contains_unbound(values):
            problems = spec.check(values)
            for problem in problems:
                self.error(pos, f"{owner}: {problem}", key=spec.name)
            if problems:
                return None
        return NodeSpec(spec.name, "skill", name, values, (), pos.file, pos.line, pos.column)

    def builtin(self, kind: KindSpec, body: YValue | None, pos: Pos, scope: Mapping[str, _Binding],
                stack: tuple[str, ...]) -> NodeSpec | None:
        if kind.category == "composite":
            return self.composite(kind, body, pos, scope, stack)
        return self.decorator(kind, body, pos, scope, stack)

    def composite(self, kind: KindSpec, body: YValue | None, pos: Pos, scope: Mapping[str, _Binding],
                  stack: tuple[str, ...]) -> NodeSpec | None:
        owner = kind.name
        mapping: YMap | None = None
        if body is None or (isinstance(body, YScalar) and body.value is None):
            children_value: YValue | None = None
        elif isinstance(body, YSeq):
            children_value = body
        elif isinstance(body, YMap):
            mapping = body
            children_value = body.values.get("children")
            if children_value is None:
                self.error(pos, f"{owner} has no 'children'", key="children",
                           expected="children: a list of nodes")
        else:
            self.error(body.pos, f"{owner} takes a list of child nodes", key=owner,
                       expected=f"{owner}: [node, ...] or {owner}: {{children: [...]}}")
            return None
        name = self.display_name(mapping, owner)
        values = self.params(owner, kind.params, mapping, pos, scope, kind.slots)
        if children_value is None:
            if mapping is None:
                self.error(pos, f"empty composite: {owner} has no children", key=owner,
                           expected="at least one child node")
            return None
        if not isinstance(children_value, YSeq):
            self.error(children_value.pos, f"the children of {owner} must be a list", key="children",
                       expected="- node\n- node")
            return None
        if not children_value.items:
            self.error(children_value.pos if mapping is not None else pos,
                       f"empty composite: {owner} has no children", key=owner, expected="at least one child node")
            return None
        children = [self.node(item, scope, stack) for item in children_value.items]
        if values is None or any(child is None for child in children):
            return None
        return NodeSpec(owner, "composite", name, values, tuple(children), pos.file, pos.line, pos.column)

    def decorator(self, kind: KindSpec, body: YValue | None, pos: Pos, scope: Mapping[str, _Binding],
                  stack: tuple[str, ...]) -> NodeSpec | None:
        owner = kind.name
        slots_text = ", ".join(kind.slots)
        if not isinstance(body, YMap):
            self.error(body.pos if body is not None else pos, f"{owner} takes a mapping with {slots_text}",
                       key=owner, expected=f"{owner}: {{{', '.join(p.name + ': ...' for p in kind.params)}"
                       f"{', ' if kind.params else ''}{', '.join(s + ': node' for s in kind.slots)}}}")
            return None
        name = self.display_name(body, owner)
        values = self.params(owner, kind.params, body, pos, scope, kind.slots)
        children: list[NodeSpec | None] = []
        for slot in kind.slots:
            item = body.values.get(slot)
            if item is None:
                self.error(pos, f"{owner} has no '{slot}'", key=slot, expected=f"{slot}: a node")
                children.append(None)
                continue
            if isinstance(item, YSeq):
                self.error(item.pos, f"'{slot}' of {owner} takes one node, not a list", key=slot,
                           expected="one node; wrap several in a sequence")
                children.append(None)
                continue
            child = self.node(item, scope, stack)
            if slot == "condition" and child is not None and child.category == "skill" \
                    and SKILLS[child.kind].category == "action":
                guards = [s.name for s in SKILLS.values() if s.category != "action"]
                self.error(Pos(child.file, child.line, child.column),
                           f"the condition of {owner} must be a condition, but {child.kind} is an action",
                           key="condition", expected=", ".join(guards))
                child = None
            children.append(child)
        if values is not None and kind.check is not None and not _contains_unbound(values):
            problems = kind.check(values)
            for problem in problems:
                self.error(pos, problem, key=owner, expected=", ".join(p.name for p in kind.params))
            if problems:
                values = None
        if values is None or any(child is None for child in children):
            return None
        return NodeSpec(owner, "decorator", name, values, tuple(c for c in children if c is not None),
                        pos.file, pos.line, pos.column)

    def subtree_call(self, subtree: _Subtree, body: YValue | None, pos: Pos, scope: Mapping[str, _Binding],
                     stack: tuple[str, ...]) -> NodeSpec | None:
        if subtree.name in stack:
            chain = " -> ".join([*stack[stack.index(subtree.name):], subtree.name])
            self.error(pos, f"recursive subtree: {chain}", key=subtree.name,
                       expected="a subtree may not call itself, directly or through others")
            return None
        if body is not None and not isinstance(body, YMap):
            if isinstance(body, YScalar) and body.value is None:
                body = None
            else:
                self.error(body.pos, f"the arguments of subtree {subtree.name} must be a mapping",
                           expected=listing(subtree.params) or "no arguments ({})")
                return None
        name = self.display_name(body, subtree.name)
        specs = [binding.param for binding in subtree.params.values() if binding.param is not None]
        args = self.params(f"subtree {subtree.name}", specs, body, pos, scope)
        if args is None or subtree.tree is None:
            return None
        inner = dict(self.globals)
        for key, binding in subtree.params.items():
            value = args.get(key, binding.value)
            inner[key] = _Binding(binding.param, value, pos)
        first_new = len(self.errors)
        self.calls.append((subtree.name, pos))
        try:
            root = self.node(subtree.tree, inner, (*stack, subtree.name))
        finally:  # also when too many errors stop the load: the ones so far still say which call
            self.calls.pop()
            for index in range(first_new, len(self.errors)):
                self.errors[index] = _called_from(self.errors[index], subtree.name, pos)
        if root is None:
            return None
        return NodeSpec(subtree.name, "subtree", name, args, (root,), pos.file, pos.line, pos.column)


def _called_from(error: MissionError, subtree: str, call: Pos) -> MissionError:
    """The error, noting the call whose arguments led to it (errors inside a subtree body)."""
    if (error.line, error.column) == (call.line, call.column) or "(in subtree " in error.message \
            or error.message.startswith("recursive subtree"):
        return error
    return MissionError(error.file, error.line, error.column,
                        f"{error.message} (in subtree {subtree} called at line {call.line})",
                        key=error.key, expected=error.expected, suggestion=error.suggestion)


def _unique(errors: Sequence[MissionError]) -> list[MissionError]:
    """One error per place and key, the first reported: a subtree body checked on its own and again for
    each call would otherwise say the same thing several times."""
    seen: set[tuple[str, int, int, str | None]] = set()
    result = []
    for error in errors:
        place = (error.file, error.line, error.column, error.key)
        if place not in seen:
            seen.add(place)
            result.append(error)
    return result


def _show(value: Any) -> str:
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}"
    return clip(repr(value))



def validate_text(text: str, file: str = "<mission>", overrides: Sequence[str] = ()) -> list[MissionError]:
    """Every error in a mission's text, sorted by position ([] when it is valid)."""
    try:
        load_mission_text(text, file, overrides)
    except MissionErrors as errors:
        return errors.errors
    return []


@dataclass
class _Outcome:
    """What checking a mission's text found; `world` is the header's world when the load was not refused."""

    mission: Mission | None
    errors: list[MissionError]
    world: tuple[str, Pos] | None


def _check(text: str, file: str, overrides: Sequence[str]) -> _Outcome:
    root, errors = read_yaml(text, file)
    checker = _Checker(file)
    checker.adopt(errors)
    parsed = [parse_override(item, index) for index, item in enumerate(overrides)]
    try:
        mission = checker.document(root, parsed) if root is not None else None
    except _Refused as refused:
        return _Outcome(None, [refused.error], None)
    except _TooManyErrors as stop:
        kept = _unique(checker.errors)[:MAX_ERRORS]
        return _Outcome(None, [*kept, too_many_errors(stop.pos)], checker.world)
    return _Outcome(mission, _unique(checker.errors), checker.world)


def load_mission_text(text: str, file: str = "<mission>", overrides: Sequence[str] = ()) -> Mission:
    """Load and validate mission YAML text; raises MissionErrors listing every problem."""
    outcome = _check(text, file, overrides)
    if outcome.errors:
        raise MissionErrors(outcome.errors)
    if outcome.mission is None:  # defensive: a failed build always records why
        raise MissionErrors([MissionError(file, 1, 1, "the mission could not be loaded")])
    return outcome.mission


def read_mission_file(path: str | Path) -> str:
    """The text of a mission file, read only when it is a regular file within MAX_FILE_BYTES.

    Checked before reading, so a huge file, /dev/zero or a fifo costs nothing; raises MissionErrors.
    """
    file = str(path)
    try:
        data = read_bounded(path, MAX_FILE_BYTES)
    except FileTooBig as exc:
        raise MissionErrors([MissionError(file, 1, 1, f"the mission file is larger than {kib(MAX_FILE_BYTES)} "
                                          f"({exc.size} bytes), the limit for a mission")]) from None
    except NotARegularFile as exc:
        raise MissionErrors([MissionError(file, 1, 1, f"the mission file is {exc}")]) from None
    except OSError as exc:
        raise MissionErrors([MissionError(file, 1, 1, f"cannot read the mission file: {exc}")]) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise MissionErrors([MissionError(file, line, column, f"the mission file is not UTF-8 text: byte "
                                          f"0x{data[exc.start]:02x} cannot be read")]) from None
    return text.replace("\r\n", "\n").replace("\r", "\n")  # as text mode reads it


def load_mission(path: str | Path, overrides: Sequence[str] = ()) -> Mission:
    """Load and validate a mission file; `overrides` are `--set` texts like "goal.x=4.0"."""
    return load_mission_text(read_mission_file(path), str(path), overrides)


def validate_file(path: str | Path, overrides: Sequence[str] = (), check_world: bool = True) -> list[MissionError]:
    """Every error in a mission file ([] when valid), and in the world it names; never raises for a bad file.

    The world is looked up as the simulator would (executive.mission.worlds), relative to the file's folder.
    """
    try:
        outcome = _check(read_mission_file(path), str(path), overrides)
    except MissionErrors as errors:
        return errors.errors
    errors = list(outcome.errors)
    if check_world and outcome.world is not None and len(errors) <= MAX_ERRORS:
        from executive.mission.worlds import world_errors

        name, pos = outcome.world
        errors += world_errors(name, pos, Path(path).parent)
    if not errors and outcome.mission is None:  # defensive, as in load_mission_text
        errors = [MissionError(str(path), 1, 1, "the mission could not be loaded")]
    return MissionErrors(errors).errors
