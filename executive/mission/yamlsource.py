"""Safe YAML reading that keeps the line and column of every key and value.

The file is only composed into YAML nodes (no Python objects are constructed from tags), then turned into
small positioned values: YMap, YSeq, YScalar. Duplicate keys, tags, aliases that loop and syntax errors all
become MissionErrors instead of exceptions, so a file with many problems reports them all.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from typing import Any, Union

from ruamel.yaml import YAML
from ruamel.yaml.error import MarkedYAMLError, YAMLError
from ruamel.yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from executive.mission.errors import MissionError

__all__ = ["Pos", "YMap", "YSeq", "YScalar", "YValue", "read_yaml", "plain"]

_CORE = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_CORE + name for name in ("str", "int", "float", "bool", "null")}
_MAX_DEPTH = 200
_MAX_VALUES = 50_000
"""Bounds on nesting and on values after alias expansion: a mission is small, an alias bomb is not."""


@dataclass(frozen=True)
class Pos:
    """A place in a file; line and column count from 1."""

    file: str
    line: int
    column: int


@dataclass
class YScalar:
    """A scalar; `rejected` marks one whose error is already reported (a forbidden tag)."""

    value: Any
    pos: Pos
    rejected: bool = False


@dataclass
class YSeq:
    items: list["YValue"]
    pos: Pos


@dataclass
class YMap:
    """A mapping; `keys` holds each key's own position (values carry theirs)."""

    values: dict[str, "YValue"]
    keys: dict[str, Pos]
    pos: Pos
    order: list[str] = field(default_factory=list)

    def items(self) -> list[tuple[str, Pos, "YValue"]]:
        return [(key, self.keys[key], self.values[key]) for key in self.order]


YValue = Union[YScalar, YSeq, YMap]


def plain(value: YValue) -> Any:
    """The value without positions: dicts, lists and scalars."""
    if isinstance(value, YScalar):
        return value.value
    if isinstance(value, YSeq):
        return [plain(item) for item in value.items]
    return {key: plain(value.values[key]) for key in value.order}


def _pos(file: str, node: Node) -> Pos:
    mark = node.start_mark
    return Pos(file, mark.line + 1, mark.column + 1)


class _Converter:
    def __init__(self, file: str, yaml: YAML) -> None:
        self.file = file
        self.yaml = yaml
        self.errors: list[MissionError] = []
        self.count = 0

    def error(self, pos: Pos, message: str, **extra: Any) -> None:
        self.errors.append(MissionError(pos.file, pos.line, pos.column, message, **extra))

    def convert(self, node: Node, path: tuple[int, ...] = ()) -> YValue:
        pos = _pos(self.file, node)
        self.count += 1
        if id(node) in path:
            self.error(pos, "an alias refers to itself (recursive YAML anchor)")
            return YScalar(None, pos, rejected=True)
        if len(path) > _MAX_DEPTH:
            self.error(pos, f"the document is nested deeper than {_MAX_DEPTH} levels")
            raise _TooBig
        if self.count > _MAX_VALUES:
            self.error(pos, f"the document expands to more than {_MAX_VALUES} values (through aliases?)")
            raise _TooBig
        inner = path + (id(node),)
        if isinstance(node, ScalarNode):
            return self.scalar(node, pos)
        if isinstance(node, SequenceNode):
            if not self.tag_ok(node, _CORE + "seq", pos):
                return YScalar(None, pos, rejected=True)
            return YSeq([self.convert(child, inner) for child in node.value], pos)
        if isinstance(node, MappingNode):
            if not self.tag_ok(node, _CORE + "map", pos):
                return YScalar(None, pos, rejected=True)
            return self.mapping(node, pos, inner)
        self.error(pos, f"unsupported YAML node {type(node).__name__}")
        return YScalar(None, pos, rejected=True)

    def tag_ok(self, node: Node, expected: str, pos: Pos) -> bool:
        if node.tag == expected:
            return True
        self.error(pos, f"YAML tag {_short_tag(node.tag)!r} is not allowed in a mission file",
                   expected="plain YAML values (numbers, strings, true/false, lists, mappings)")
        return False

    def scalar(self, node: ScalarNode, pos: Pos) -> YScalar:
        if node.tag not in _SCALAR_TAGS:
            self.error(pos, f"YAML tag {_short_tag(node.tag)!r} is not allowed in a mission file",
                       expected="plain YAML values (numbers, strings, true/false, lists, mappings)")
            return YScalar(None, pos, rejected=True)
        try:
            return YScalar(self.yaml.constructor.construct_object(node, deep=True), pos)
        except (YAMLError, ValueError) as exc:
            self.error(pos, f"cannot read the value {node.value!r}: {exc}")
            return YScalar(None, pos, rejected=True)

    def mapping(self, node: MappingNode, pos: Pos, path: tuple[int, ...]) -> YMap:
        result = YMap({}, {}, pos)
        for key_node, value_node in node.value:
            key_pos = _pos(self.file, key_node)
            if isinstance(key_node, ScalarNode) and (key_node.tag == _CORE + "merge" or key_node.value == "<<"):
                self.error(key_pos, "YAML merge keys (<<) are not supported in a mission file; "
                           "use subtrees to share structure", key="<<")
                continue
            if not isinstance(key_node, ScalarNode) or key_node.tag not in _SCALAR_TAGS:
                self.error(key_pos, "a mapping key must be a plain name")
                continue
            key = str(key_node.value)
            value = self.convert(value_node, path)
            if key in result.values:
                first = result.keys[key]
                self.error(key_pos, f"duplicate key '{key}' (first given at line {first.line})", key=key)
                continue
            result.values[key] = value
            result.keys[key] = key_pos
            result.order.append(key)
        return result


class _TooBig(Exception):
    """Stops converting a document that is too deep or too large; its error is already recorded."""


def _short_tag(tag: str) -> str:
    return "!!" + tag[len(_CORE):] if tag.startswith(_CORE) else tag


def read_yaml(text: str, file: str) -> tuple[YValue | None, list[MissionError]]:
    """Compose `text` safely into positioned values; returns (document or None, errors)."""
    yaml = YAML(typ="safe", pure=True)
    try:
        nodes = list(yaml.compose_all(io.StringIO(text)))
    except RecursionError:
        return None, [MissionError(file, 1, 1, "the document is nested too deeply to read")]
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        problem = exc.problem or "invalid YAML"
        context = ""
        if exc.context:
            started = exc.context_mark
            at = f" started at line {started.line + 1}" if started is not None and started is not mark else ""
            context = f" ({exc.context}{at})"
        return None, [MissionError(file, line, column, f"YAML syntax error: {problem}{context}")]
    except YAMLError as exc:
        return None, [MissionError(file, 1, 1, f"YAML error: {exc}")]
    nodes = [node for node in nodes if node is not None]
    if not nodes:
        return None, [MissionError(file, 1, 1, "the file is empty",
                                   expected="a mapping with the keys mission, parameters, subtrees, tree")]
    converter = _Converter(file, yaml)
    try:
        document = converter.convert(nodes[0])
    except _TooBig:
        return None, converter.errors
    for extra in nodes[1:]:
        pos = _pos(file, extra)
        converter.error(pos, "a mission file holds one YAML document; remove the extra '---' document")
    return document, converter.errors
