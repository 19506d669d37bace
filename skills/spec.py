"""Skill parameter declarations and the skill registry.

A skill's parameters are declared once, here in data, so that the mission validator, the JSON Schema
generator and `sk8o show` all read the same declaration. So are its blackboard ports: the keys it reads
and writes (`reads=`, `writes=`, names from skills.keys), which the blackboard enforces while the skill
runs (skills.context.Blackboard). The py_trees behaviour class is attached to its spec by name later
(`attach_behaviour`), so a spec can exist before, and independently of, its class.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from skills.goal_range import goal_problem
from skills.keys import KEYS

__all__ = [
    "PARAM_TYPES",
    "UNIT_SUFFIXES",
    "Param",
    "SkillSpec",
    "SpecError",
    "SKILLS",
    "register_skill",
    "attach_behaviour",
    "behaviour_for",
    "get_skill",
    "check_value",
]

PARAM_TYPES: tuple[str, ...] = ("float", "int", "bool", "str", "point2", "points2")
"""Value types a parameter can have. point2 is {x, y} in metres, map frame; points2 a list of them."""

UNIT_SUFFIXES: dict[str, str] = {
    "m": "_m",
    "m/s": "_mps",
    "deg/s": "_dps",
    "rad/s": "_rps",
    "s": "_s",
    "Hz": "_hz",
    "cells": "_cells",
}
"""Units a parameter can carry, and the suffix its key must end with: the unit is spelled in the key."""

SKILL_CATEGORIES: tuple[str, ...] = ("action", "condition", "guard")

_TYPE_WORDS = {
    "float": "a number",
    "int": "an integer",
    "bool": "true or false",
    "str": "a string",
    "point2": "a point {x, y} in metres",
    "points2": "a list of points {x, y} in metres",
}


class SpecError(ValueError):
    """A skill or parameter declaration is inconsistent (a programming error, found at import)."""


@dataclass(frozen=True)
class Param:
    """One declared parameter of a skill, composite or decorator.

    `min`/`max` bound the value for float and int, and the number of points for points2; both inclusive.
    A parameter with a unit must end its name with that unit's suffix (`max_speed_mps` for m/s), except
    point types, whose unit (metres) is implied by the coordinates.
    """

    name: str
    type: str
    unit: str = ""
    default: Any = None
    min: float | None = None
    max: float | None = None
    required: bool = False
    doc: str = ""
    choices: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.type not in PARAM_TYPES:
            raise SpecError(f"parameter {self.name!r}: type {self.type!r} is not one of {PARAM_TYPES}")
        if self.unit and self.unit not in UNIT_SUFFIXES:
            raise SpecError(f"parameter {self.name!r}: unit {self.unit!r} is not one of {list(UNIT_SUFFIXES)}")
        if self.unit and self.type not in ("point2", "points2"):
            suffix = UNIT_SUFFIXES[self.unit]
            if not self.name.endswith(suffix):
                raise SpecError(f"parameter {self.name!r} is in {self.unit} so its name must end in {suffix!r}")
        if self.required and self.default is not None:
            raise SpecError(f"parameter {self.name!r} is required, so it cannot have a default")
        if self.default is not None:
            problem = check_value(self, self.default)
            if problem:
                raise SpecError(f"parameter {self.name!r}: default {self.default!r} is invalid: {problem}")

    @property
    def stem(self) -> str:
        """The name without its unit suffix (`max_speed` for `max_speed_mps`), used to spot unit mix-ups."""
        suffix = UNIT_SUFFIXES.get(self.unit, "")
        if suffix and self.name.endswith(suffix):
            return self.name[: -len(suffix)]
        return self.name

    def describe(self) -> str:
        """Short human text of what the parameter expects: type, unit, range, choices."""
        text = _TYPE_WORDS[self.type]
        if self.unit and self.type not in ("point2", "points2"):
            text += f" in {self.unit}"
        if self.choices:
            text += " (one of: " + ", ".join(self.choices) + ")"
        bounds = _bounds_text(self)
        if bounds:
            text += f", {bounds}"
        return text


def _bounds_text(param: Param) -> str:
    noun = " points" if param.type == "points2" else ""
    if param.min is not None and param.max is not None:
        return f"in [{_num(param.min)}, {_num(param.max)}]{noun}"
    if param.min is not None:
        return f">= {_num(param.min)}{noun}"
    if param.max is not None:
        return f"<= {_num(param.max)}{noun}"
    return ""


def _num(value: float) -> str:
    return f"{value:g}"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _point_problem(value: Any) -> str:
    if isinstance(value, Mapping):
        keys = set(value)
        if keys != {"x", "y"}:
            return f"a point needs exactly the keys x and y (metres), got {sorted(map(str, keys))}"
        coords = [value["x"], value["y"]]
    elif isinstance(value, Sequence) and not isinstance(value, str):
        if len(value) != 2:
            return f"a point needs 2 coordinates [x, y] in metres, got {len(value)}"
        coords = list(value)
    else:
        return f"expected a point {{x: ..., y: ...}} in metres, got {_type_name(value)} {value!r}"
    for coord in coords:
        if not _is_number(coord) or not math.isfinite(coord):
            return f"point coordinates must be finite numbers in metres, got {coord!r}"
    # A map-frame point (a goal, a waypoint) obeys the goal range: 1e308 m is a typo, not a place.
    problem = goal_problem(float(coords[0]), float(coords[1]))
    return f"point {problem}" if problem else ""


def _type_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, Mapping):
        return "mapping"
    if isinstance(value, Sequence):
        return "list"
    return type(value).__name__


def check_value(param: Param, value: Any) -> str:
    """Return what is wrong with `value` for `param` ("" when it is valid).

    Used by the mission validator for every value and by `Param` for its own default.
    """
    kind = param.type
    if kind == "bool":
        if not isinstance(value, bool):
            return f"expected true or false, got {_type_name(value)} {value!r}"
        return ""
    if kind == "str":
        if not isinstance(value, str):
            return f"expected a string, got {_type_name(value)} {value!r}"
        if param.choices and value not in param.choices:
            return f"{value!r} is not one of: " + ", ".join(param.choices)
        return ""
    if kind in ("float", "int"):
        if kind == "int" and not (isinstance(value, int) and not isinstance(value, bool)):
            return f"expected an integer, got {_type_name(value)} {value!r}"
        if not _is_number(value):
            hint = ""
            if isinstance(value, str) and param.unit:
                hint = f"; write the number alone, the unit ({param.unit}) is in the key name"
            in_unit = f" in {param.unit}" if param.unit else ""
            return f"expected a number{in_unit}, got {_type_name(value)} {value!r}{hint}"
        if not math.isfinite(value):
            return f"expected a finite number, got {value!r}"
        unit = f" {param.unit}" if param.unit else ""
        if param.min is not None and value < param.min:
            return f"{_num(value)}{unit} is below the minimum {_num(param.min)}{unit}"
        if param.max is not None and value > param.max:
            return f"{_num(value)}{unit} is above the maximum {_num(param.max)}{unit}"
        return ""
    if kind == "point2":
        return _point_problem(value)
    # points2
    if isinstance(value, (str, Mapping)) or not isinstance(value, Sequence):
        return f"expected a list of points {{x: ..., y: ...}}, got {_type_name(value)} {value!r}"
    for index, point in enumerate(value):
        problem = _point_problem(point)
        if problem:
            return f"point {index}: {problem}"
    if param.min is not None and len(value) < param.min:
        return f"{len(value)} points given, at least {_num(param.min)} needed"
    if param.max is not None and len(value) > param.max:
        return f"{len(value)} points given, at most {_num(param.max)} allowed"
    return ""


CheckFn = Callable[[Mapping[str, Any]], list[str]]
"""A cross-parameter check: receives all resolved parameters, returns the problems ([] when fine)."""


@dataclass
class SkillSpec:
    """What a mission writer can say about one skill: its name, parameters, category and contract.

    category: "action" (does something, may stay RUNNING), "condition" (answers a question at once),
    "guard" (a condition that may only wrap a driving branch in `guard`/`while`).
    reads, writes: the blackboard keys (skills.keys) the skill may read and may write or delete; () when
    none, None when not declared (then the blackboard refuses the skill every key). Writing does not imply
    reading: a skill that updates a key (reads it, then writes it) declares it in both.
    `behaviour` is the py_trees class that implements the skill, attached later by `attach_behaviour`.
    """

    name: str
    params: tuple[Param, ...]
    doc: str
    category: str = "action"
    check: CheckFn | None = None
    behaviour: type | None = None
    reads: Sequence[str] | None = None  # any sequence of keys; a tuple once __post_init__ has checked it
    writes: Sequence[str] | None = None
    _by_name: dict[str, Param] = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        if self.category not in SKILL_CATEGORIES:
            raise SpecError(f"skill {self.name!r}: category {self.category!r} is not one of {SKILL_CATEGORIES}")
        for param in self.params:
            if param.name in self._by_name:
                raise SpecError(f"skill {self.name!r} declares parameter {param.name!r} twice")
            if param.name == "name":
                raise SpecError(f"skill {self.name!r}: 'name' is reserved for the node's display name")
            self._by_name[param.name] = param
        self.reads = _ports(self.name, "reads", self.reads)
        self.writes = _ports(self.name, "writes", self.writes)

    def param(self, name: str) -> Param | None:
        """The declared parameter called `name`, or None."""
        return self._by_name.get(name)

    @property
    def declares_ports(self) -> bool:
        """True when the skill says which blackboard keys it reads and writes (even none)."""
        return self.reads is not None and self.writes is not None

    def ports_text(self) -> str:
        """The ports as one short line: `reads goal, path; writes path`, as show, schema and docs print them."""
        if not self.declares_ports:
            return "blackboard ports not declared"
        reads = ", ".join(self.reads or ()) or "nothing"
        writes = ", ".join(self.writes or ()) or "nothing"
        return f"reads {reads}; writes {writes}"

    def attach(self, cls: type) -> type:
        """Attach the behaviour class; returns it so this can be used as a class decorator.

        The class learns its spec (`cls.skill_spec`), so every instance knows its blackboard ports.
        """
        if self.behaviour is not None and self.behaviour is not cls:
            raise SpecError(f"skill {self.name!r} already has behaviour {self.behaviour.__qualname__}")
        other = cls.__dict__.get("skill_spec")
        if other is not None and other is not self:
            raise SpecError(f"{cls.__qualname__} already implements skill {other.name!r}, not also {self.name!r}")
        self.behaviour = cls
        cls.skill_spec = self  # type: ignore[attr-defined]
        return cls


def _ports(skill: str, which: str, keys: Sequence[str] | None) -> tuple[str, ...] | None:
    """Check one side of a skill's ports: known blackboard keys (skills.keys), each once."""
    if keys is None:
        return None
    if isinstance(keys, str):
        raise SpecError(f"skill {skill!r}: {which} must be a tuple of keys, not the string {keys!r} "
                        f"(write {which}=({keys!r},))")
    ports = tuple(keys)
    for key in ports:
        if key not in KEYS:
            raise SpecError(f"skill {skill!r} {which} blackboard key {key!r}, which skills.keys does not define; "
                            f"known keys: {', '.join(KEYS)}")
        if ports.count(key) > 1:
            raise SpecError(f"skill {skill!r} {which} blackboard key {key!r} twice")
    return ports


SKILLS: dict[str, SkillSpec] = {}
"""Every registered skill by name. Filled by `register_skill` (see skills/catalogue.py)."""


def register_skill(
    name: str,
    params: Sequence[Param] = (),
    doc: str = "",
    category: str = "action",
    check: CheckFn | None = None,
    behaviour: type | None = None,
    reads: Sequence[str] | None = None,
    writes: Sequence[str] | None = None,
) -> SkillSpec:
    """Declare a skill, its parameters and its blackboard ports once; the validator, schema, `sk8o show`
    and the blackboard read it.

    reads, writes: the skills.keys names the skill reads and writes (or deletes); pass () for none.
    Left out (None), the skill may touch no key at all and the tests report it undeclared.
    """
    if not name.isidentifier() or name != name.lower():
        raise SpecError(f"skill name {name!r} must be a lower-case identifier")
    if name in SKILLS:
        raise SpecError(f"skill {name!r} is registered twice")
    spec = SkillSpec(name=name, params=tuple(params), doc=doc, category=category, check=check,
                     behaviour=None, reads=reads, writes=writes)
    if behaviour is not None:
        spec.attach(behaviour)
    SKILLS[name] = spec
    return spec


def get_skill(name: str) -> SkillSpec:
    """The spec of a registered skill; KeyError with the known names otherwise."""
    try:
        return SKILLS[name]
    except KeyError:
        raise KeyError(f"no skill {name!r}; registered: {', '.join(sorted(SKILLS))}") from None


def attach_behaviour(name: str, cls: type) -> type:
    """Attach the py_trees behaviour class `cls` to the registered skill `name`."""
    return get_skill(name).attach(cls)


def behaviour_for(name: str) -> Callable[[type], type]:
    """Class decorator: `@behaviour_for("follow_carrot")` attaches the class to that skill's spec."""

    def decorate(cls: type) -> type:
        return attach_behaviour(name, cls)

    return decorate
