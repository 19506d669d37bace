"""`$name` and `$name.field` in parameter values: substituted from the parameters in scope.

`$$` at the start is a literal `$`. A field is `x`/`y` of a point or an index into a list of points; while a
subtree is checked on its own, a field of an Unbound argument is an Unbound of the field's type. Every list
and mapping item a value holds is counted against MAX_TREE_VALUES, since every use copies the whole value.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from executive.mission.bindings import INVALID, Binding, Unbound, count_items
from executive.mission.budget import Budget
from executive.mission.errors import clip, listing, nearest
from executive.mission.limits import MAX_TREE_VALUES
from executive.mission.report import Report
from executive.mission.yamlsource import YMap, YSeq, YValue
from skills.spec import Param

__all__ = ["REFERENCE", "Resolver"]

REFERENCE = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)((?:\.[A-Za-z0-9_]+)*)$")


class Resolver:
    """Resolves parameter values against a scope, reporting to `report` and counting values in `budget`."""

    def __init__(self, report: Report, budget: Budget) -> None:
        self.report = report
        self.budget = budget

    def resolve(self, value: YValue, scope: Mapping[str, Binding]) -> Any:
        """The plain value with every `$name` / `$name.field` substituted; INVALID after an error."""
        if isinstance(value, YSeq):
            self.budget.count_values(len(value.items), value.pos, "this list")
            items = [self.resolve(item, scope) for item in value.items]
            return INVALID if any(item is INVALID for item in items) else items
        if isinstance(value, YMap):
            self.budget.count_values(len(value.order), value.pos, "this mapping")
            result = {key: self.resolve(item, scope) for key, _, item in value.items()}
            return INVALID if any(item is INVALID for item in result.values()) else result
        if value.rejected:
            return INVALID
        raw = value.value
        if not isinstance(raw, str) or not raw.startswith("$"):
            return raw
        if raw.startswith("$$"):
            return raw[1:]
        match = REFERENCE.match(raw)
        if match is None:
            self.report.error(value.pos, f"malformed reference '{raw}'",
                              expected="$name or $name.field (write $$ for a literal $)")
            return INVALID
        name, fields = match.group(1), [part for part in match.group(2).split(".") if part]
        binding = scope.get(name)
        if binding is None:
            near = nearest(name, scope)
            self.report.error(value.pos, f"unknown reference '${clip(name)}'", key=raw,
                              expected=listing(scope, prefix="$") or "no parameters are declared",
                              suggestion="$" + near if near else None)
            return INVALID
        current = binding.value
        if current is INVALID:
            return INVALID  # the declaration's error is already reported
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
            self.report.error(value.pos, f"reference '{clip(raw)}': parameter '{name}' has no field "
                              f"'{clip(part)}'", key=raw)
            return INVALID
        if isinstance(current, (Mapping, list, tuple)):
            self.budget.count_values(count_items(current, MAX_TREE_VALUES), value.pos, f"this use of {clip(raw)}")
        return current
