"""Does a bus message match a `where:` mapping of a scenario file? Shared by events and expectations.

`where` names fields of the topic's message: a plain value must be equal (an enum by its name, e.g.
`state: LOST`), a mapping of comparisons ({lt|le|gt|ge|eq|ne: V} or {matches: REGEX}) must all hold, a
mapping for a sub-message recurses, and a list field matches when any of its elements does (so
`nodes: {name: "to the first goal", status: FAILURE}` finds one node of a tree snapshot).
"""

from __future__ import annotations

import operator
import re
from typing import Any

from google.protobuf.descriptor import FieldDescriptor
from google.protobuf.message import Message

_OPS = {"lt": operator.lt, "le": operator.le, "gt": operator.gt, "ge": operator.ge, "eq": operator.eq,
        "ne": operator.ne}
COMPARISONS = frozenset(_OPS) | {"matches"}


def is_comparison(value: Any) -> bool:
    return isinstance(value, dict) and bool(value) and set(value) <= COMPARISONS


def matches(msg: Message, where: dict[str, Any] | None) -> bool:
    """True when every field named in ``where`` matches (an empty ``where`` matches any message)."""
    for name, wanted in (where or {}).items():
        field = msg.DESCRIPTOR.fields_by_name.get(name)
        if field is None:
            return False
        value = getattr(msg, name)
        if _is_repeated(field):
            if not any(_value_matches(field, item, wanted) for item in value):
                return False
        elif not _value_matches(field, value, wanted):
            return False
    return True


def _is_repeated(field: FieldDescriptor) -> bool:
    repeated = getattr(field, "is_repeated", None)  # protobuf >= 5.28; `label` before it
    return bool(repeated) if repeated is not None else field.label == FieldDescriptor.LABEL_REPEATED


def _value_matches(field: FieldDescriptor, value: Any, wanted: Any) -> bool:
    if field.message_type is not None and isinstance(wanted, dict) and not is_comparison(wanted):
        return matches(value, wanted)
    if field.enum_type is not None:
        named = field.enum_type.values_by_number.get(value)
        value = named.name if named is not None else value
    if is_comparison(wanted):
        for op, operand in wanted.items():
            if op == "matches":
                if re.search(str(operand), str(value)) is None:
                    return False
            else:
                try:
                    if not _OPS[op](value, operand):
                        return False
                except TypeError:
                    return False
        return True
    if isinstance(wanted, float) or isinstance(value, float):
        try:
            return abs(float(value) - float(wanted)) <= 1e-9 * max(1.0, abs(float(wanted)))
        except (TypeError, ValueError):
            return False
    return bool(value == wanted)
