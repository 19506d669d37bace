"""Load a mission file into a validated NodeSpec tree, collecting every error of the file in one pass.

Order of work: read YAML safely with positions (yamlsource), read the header and the parameter declarations
(declarations), apply `--set` overrides (overrides), check every subtree definition once, then build the
tree (nodes), expanding subtree calls with their arguments and substituting `$references` (references).
Nothing raises until the end: `load_mission` raises one MissionErrors with all problems sorted by position;
`validate_text` returns them. The bounds of executive.mission.limits on the expanded tree are counted as it is
built (budget): the first one crossed stops the load with a single error. `validate_file` also checks the
world the mission names (executive.mission.worlds).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import skills.catalogue  # noqa: F401  (registers the skills)
from common.yamlpos import byte_position
from executive.mission.budget import Budget, Refused
from executive.mission.declarations import (
    HEADER_KEYS,
    TOP_KEYS,
    check_top_level,
    read_declarations,
    read_header,
    read_subtrees,
)
from executive.mission.errors import MissionError, MissionErrors
from executive.mission.limits import MAX_ERRORS, MAX_FILE_BYTES, FileTooBig, NotARegularFile, kib, read_bounded
from executive.mission.model import Mission
from executive.mission.nodes import NodeChecker
from executive.mission.overrides import Override, apply_override, parse_override
from executive.mission.report import Report, TooManyErrors, unique
from executive.mission.yamlsource import Pos, YValue, read_yaml, too_many_errors

__all__ = ["load_mission", "load_mission_text", "read_mission_file", "validate_file", "validate_text",
           "TOP_KEYS", "HEADER_KEYS"]


class _Document:
    """One mission's text being checked: the errors so far, the bounds spent, the world its header names."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.report = Report()
        self.budget = Budget()
        self.world: tuple[str, Pos] | None = None  # the header's world and where it is written

    def check(self, root: YValue, overrides: Sequence[Override]) -> Mission | None:
        if not check_top_level(root, self.report):
            return None
        header = read_header(root, self.report)
        if header.world is not None and header.world_pos is not None:
            self.world = (header.world, header.world_pos)
        parameters = read_declarations(root.values.get("parameters"), "parameters", need_default=True,
                                       report=self.report)
        for override in overrides:
            apply_override(override, parameters, self.report)
        subtrees = read_subtrees(root.values.get("subtrees"), self.report)
        nodes = NodeChecker(self.report, self.budget, subtrees, parameters)
        for subtree in subtrees.values():
            nodes.subtree_definition(subtree)
        tree_value = root.values.get("tree")
        if tree_value is None:
            self.report.error(root.pos, "the mission has no 'tree'", key="tree",
                              expected="tree: a node, e.g. a sequence of skills")
            return None
        tree = nodes.tree(tree_value)
        if tree is None or header.name is None:
            return None
        values = {key: binding.value for key, binding in parameters.items() if binding.param}
        line, column = (header.world_pos.line, header.world_pos.column) if header.world_pos else (0, 0)
        return Mission(name=header.name, description=header.description, world=header.world, parameters=values,
                       tree=tree, file=self.file, subtrees=tuple(subtrees), world_line=line, world_column=column)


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
    document = _Document(file)
    document.report.adopt(errors)
    parsed = [parse_override(item, index) for index, item in enumerate(overrides)]
    try:
        mission = document.check(root, parsed) if root is not None else None
    except Refused as refused:
        return _Outcome(None, [refused.error], None)
    except TooManyErrors as stop:
        kept = unique(document.report.errors)[:MAX_ERRORS]
        return _Outcome(None, [*kept, too_many_errors(stop.pos)], document.world)
    return _Outcome(mission, unique(document.report.errors), document.world)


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
        line, column = byte_position(data, exc.start)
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
    except MissionErrors as exc:
        return exc.errors
    errors = list(outcome.errors)
    if check_world and outcome.world is not None and len(errors) <= MAX_ERRORS:
        from executive.mission.worlds import world_errors

        name, pos = outcome.world
        errors += world_errors(name, pos, Path(path).parent)
    if not errors and outcome.mission is None:  # defensive, as in load_mission_text
        errors = [MissionError(str(path), 1, 1, "the mission could not be loaded")]
    return MissionErrors(errors).errors
