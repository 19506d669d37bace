"""`--set name=value` / `--set name.field=value` overrides of mission parameters from the command line."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from executive.mission.yamlsource import plain, read_yaml

__all__ = ["Override", "parse_override"]

_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*$")


@dataclass(frozen=True)
class Override:
    """One parsed override; `problem` is set (and the rest empty) when the text cannot be read."""

    text: str
    path: tuple[str, ...]
    value: Any
    source: str
    problem: str = ""


def parse_override(text: str, index: int = 0) -> Override:
    """Parse "goal.x=4.0"; the value is read as YAML (4.0, true, [1, 2], {x: 1, y: 2}), never code."""
    source = f"<--set #{index + 1}>"
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not _PATH.match(name):
        return Override(text, (), None, source,
                        problem=f"--set {text!r}: expected name=value or name.field=value")
    document, errors = read_yaml(raw if raw.strip() else "''", source)
    if errors or document is None:
        reason = errors[0].message if errors else "empty value"
        return Override(text, (), None, source, problem=f"--set {text!r}: cannot read the value: {reason}")
    return Override(text, tuple(name.split(".")), plain(document), source)
