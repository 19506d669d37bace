"""What a name in scope stands for while a mission is checked, and how parameter values are normalised.

A `Binding` is a declared parameter (or subtree argument) with its value: a plain value, `Unbound` while
a subtree's definition is checked on its own (its arguments have no values yet), or `INVALID` when its
declaration had an error (references to it then say nothing more).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from executive.mission.errors import clip
from executive.mission.yamlsource import Pos
from skills.spec import UNIT_SUFFIXES, Param

__all__ = ["INVALID", "SUFFIX_TO_UNIT", "Binding", "Unbound", "contains_unbound", "count_items", "infer_type",
           "normalise", "show", "unit_of"]

INVALID = object()
"""A value whose error is already reported."""
SUFFIX_TO_UNIT = {suffix: unit for unit, suffix in UNIT_SUFFIXES.items()}


@dataclass(frozen=True)
class Unbound:
    """A subtree parameter without a value while its definition is checked on its own."""

    param: Param


@dataclass
class Binding:
    """A parameter in scope; param None and value INVALID when its declaration had an error."""

    param: Param | None
    value: Any
    pos: Pos


def count_items(value: Any, limit: int) -> int:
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


def contains_unbound(value: Any) -> bool:
    if isinstance(value, Unbound):
        return True
    if isinstance(value, Mapping):
        return any(contains_unbound(item) for item in value.values())
    if isinstance(value, (list, tuple)):
        return any(contains_unbound(item) for item in value)
    return False


def normalise(param: Param, value: Any) -> Any:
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


def infer_type(value: Any, name: str) -> str | None:
    """The type of a short-form declaration `name: value` (None when no type fits)."""
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "float" if unit_of(name) else "int"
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


def unit_of(name: str) -> str:
    """The unit a name's suffix spells ("" when it has none): duration_s -> "s"."""
    for suffix, unit in SUFFIX_TO_UNIT.items():
        if name.endswith(suffix) and len(name) > len(suffix):
            return unit
    return ""


def show(value: Any) -> str:
    """A value as a message quotes it: finite floats as %g, anything else clipped repr."""
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}"
    return clip(repr(value))
