"""`--set name=value` / `--set name.field=value` overrides of mission parameters from the command line.

`parse_override` reads the text; `apply_override` checks it against the mission's declared parameters and
replaces the value (errors point at `<--set #N>`, line 1, column 1).
"""

from __future__ import annotations

import copy
import re
from collections.abc import MutableMapping
from dataclasses import dataclass
from typing import Any

from executive.mission.bindings import Binding, normalise
from executive.mission.errors import clip, listing, nearest
from executive.mission.report import Report
from executive.mission.yamlsource import Pos, plain, read_yaml
from skills.spec import check_value

__all__ = ["Override", "parse_override", "apply_override"]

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


def apply_override(override: Override, parameters: MutableMapping[str, Binding], report: Report) -> None:
    """Set the mission parameter `override` names in `parameters` (its declarations), or report why not."""
    pos = Pos(override.source, 1, 1)
    if override.problem:
        report.error(pos, override.problem, expected="--set name=value or --set name.field=value")
        return
    binding = parameters.get(override.path[0])
    if binding is None:
        report.error(pos, f"--set {override.text}: the mission has no parameter '{override.path[0]}'",
                     key=override.path[0], expected=listing(parameters) or "no parameters",
                     suggestion=nearest(override.path[0], parameters))
        return
    if binding.param is None:
        return  # its declaration error is already reported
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
                report.error(pos, f"--set {override.text}: parameter '{override.path[0]}' "
                             f"({binding.param.type}) has no field '{part}'", key=override.text)
                return
    problem = check_value(binding.param, value)
    if problem:
        report.error(pos, f"--set {override.text}: {clip(problem, 300)}", key=override.path[0],
                     expected=binding.param.describe())
        return
    parameters[override.path[0]] = Binding(binding.param, normalise(binding.param, value), pos)
