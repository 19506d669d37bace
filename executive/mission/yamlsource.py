"""Safe YAML reading that keeps the line and column of every key and value.

The file is only composed into YAML nodes (no Python objects are constructed from tags), then turned into
small positioned values: YMap, YSeq, YScalar. Plain text is composed from libyaml's events
(executive.mission.yamlfast: the same nodes, much sooner), everything else by ruamel. Duplicate keys,
tags, aliases that loop and syntax errors all become MissionErrors instead of exceptions, so a file with
many problems reports them all.

What a hostile file could make expensive is bounded (executive.mission.limits), each with a positioned error:
the text's size, nesting and alias expansion are checked while composing, so an alias bomb or a list
nested 100,000 deep stops at the event that crosses the bound; scalars and keys have a maximum length.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from typing import Any, Union

from ruamel.yaml import YAML
from ruamel.yaml.composer import Composer
from ruamel.yaml.error import MarkedYAMLError, YAMLError
from ruamel.yaml.events import AliasEvent
from ruamel.yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from common.yamlpos import mark_position
from executive.mission.errors import MissionError, clip
from executive.mission.limits import MAX_DEPTH, MAX_ERRORS, MAX_FILE_BYTES, MAX_SCALAR_CHARS, MAX_VALUES, kib
from executive.mission.yamlfast import compose_plain

__all__ = ["Pos", "YMap", "YSeq", "YScalar", "YValue", "read_yaml", "plain", "too_many_errors"]

_CORE = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_CORE + name for name in ("str", "int", "float", "bool", "null")}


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
    return Pos(file, *mark_position(node.start_mark))


class _Refused(Exception):
    """Composing stopped at an event past a bound; `mark` is where, `message` the error."""

    def __init__(self, mark: Any, message: str) -> None:
        super().__init__(message)
        self.mark = mark
        self.message = message


class _BoundedComposer(Composer):
    """ruamel's composer, stopped at the first event nested too deep or past MAX_VALUES.

    An alias counts as the whole value it repeats (known once its anchor's node is composed), so a
    billion-laughs file stops at its first alias that crosses the bound instead of being expanded later.
    The check comes before ruamel recurses, so nesting never reaches Python's recursion limit.
    """

    def __init__(self, loader: Any = None) -> None:
        super().__init__(loader)
        self.nesting = 0
        self.expanded = 0
        self.sizes: dict[int, int] = {}

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.parser.peek_event()
        if isinstance(event, AliasEvent):
            target = self.anchors.get(event.anchor)
            self.spend(self.sizes.get(id(target), 1), event, " at this alias")
            return super().compose_node(parent, index)
        self.spend(1, event, "")
        if self.nesting >= MAX_DEPTH:
            raise _Refused(event.start_mark, f"the document is nested deeper than {MAX_DEPTH} levels")
        before = self.expanded
        self.nesting += 1
        try:
            node = super().compose_node(parent, index)
        finally:
            self.nesting -= 1
        if node.anchor is not None:
            self.sizes[id(node)] = self.expanded - before
        return node

    def spend(self, count: int, event: Any, where: str) -> None:
        self.expanded += count
        if self.expanded > MAX_VALUES:
            raise _Refused(event.start_mark, f"the document expands to more than {MAX_VALUES} values{where}")


_OPENS_AFTER = set("[{,")
_OPENS_AFTER_BLANK = set(":-?")
"""A '[' or '{' opens a flow collection at a line's start, after one of _OPENS_AFTER, or after one of
_OPENS_AFTER_BLANK and a blank ("key: [", "- ["); anywhere else it is part of a plain scalar."""


def _flow_too_deep(text: str) -> tuple[int, int] | None:
    """Where one line opens more than MAX_DEPTH flow collections, found before ruamel scans it.

    ruamel's scanner keeps a possible key for every open flow collection within 1024 characters and
    rescans them all per token, so one line of a thousand '[' costs it seconds before the composer sees a
    single event. Only lines with that many brackets are looked at; quotes and comments are skipped.
    """
    for number, line in enumerate(text.split("\n"), 1):
        if line.count("[") + line.count("{") > MAX_DEPTH:
            column = _deep_column(line)
            if column:
                return number, column
    return None


def _deep_column(line: str) -> int:
    """The column of the first flow opener past MAX_DEPTH levels on this line (0: none)."""
    depth, quote, last, before = 0, "", "", ""  # last: the last non-blank character; before: the previous one
    for column, char in enumerate(line, 1):
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char == "#" and before in ("", " ", "\t"):
            return 0
        elif char in "[{":
            opens = not last or last in _OPENS_AFTER or (last in _OPENS_AFTER_BLANK and before in " \t")
            if not opens:
                return 0  # text of a plain scalar (or a syntax error ruamel will name)
            depth += 1
            if depth > MAX_DEPTH:
                return column
        elif char in "]}":
            depth = max(depth - 1, 0)
        if not quote and char not in " \t":
            last = char
        before = char
    return 0


class _Converter:
    def __init__(self, file: str, yaml: YAML) -> None:
        self.file = file
        self.yaml = yaml
        self.errors: list[MissionError] = []
        self.count = 0

    def error(self, pos: Pos, message: str, **extra: Any) -> None:
        if len(self.errors) >= MAX_ERRORS:
            self.errors.append(too_many_errors(pos))
            raise _TooBig
        self.errors.append(MissionError(pos.file, pos.line, pos.column, message, **extra))

    def convert(self, node: Node, path: tuple[int, ...] = ()) -> YValue:
        pos = _pos(self.file, node)
        self.count += 1
        if id(node) in path:
            self.error(pos, "an alias refers to itself (recursive YAML anchor)")
            return YScalar(None, pos, rejected=True)
        if len(path) > MAX_DEPTH:
            self.error(pos, f"the document is nested deeper than {MAX_DEPTH} levels")
            raise _TooBig
        if self.count > MAX_VALUES:
            self.error(pos, f"the document expands to more than {MAX_VALUES} values (through aliases?)")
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
        if len(node.value) > MAX_SCALAR_CHARS:
            self.error(pos, f"a value longer than {MAX_SCALAR_CHARS} characters ({len(node.value)})")
            return YScalar(None, pos, rejected=True)
        if node.tag not in _SCALAR_TAGS:
            self.error(pos, f"YAML tag {_short_tag(node.tag)!r} is not allowed in a mission file",
                       expected="plain YAML values (numbers, strings, true/false, lists, mappings)")
            return YScalar(None, pos, rejected=True)
        try:
            return YScalar(self.yaml.constructor.construct_object(node, deep=True), pos)
        except (YAMLError, ValueError) as exc:
            self.error(pos, f"cannot read the value {clip(node.value)!r}: {clip(str(exc), 200)}")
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
            if len(key) > MAX_SCALAR_CHARS:  # kept, with its value marked as reported: no "empty mapping"
                self.error(key_pos, f"a key longer than {MAX_SCALAR_CHARS} characters ({len(key)})")
                value: YValue = YScalar(None, _pos(self.file, value_node), rejected=True)
            else:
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
    """Stops converting a document that is too deep, too large or too wrong; its error is already recorded."""


def too_many_errors(pos: Pos) -> MissionError:
    """The error that ends a report cut at MAX_ERRORS, placed where the next error was found."""
    return MissionError(pos.file, pos.line, pos.column,
                        f"too many errors: stopped after {MAX_ERRORS}; fix these and validate again")


def oversized(text: str) -> int:
    """The UTF-8 size of `text` when it is over MAX_FILE_BYTES, else 0 (cheap for short texts)."""
    if len(text) <= MAX_FILE_BYTES // 4:
        return 0
    size = len(text.encode("utf-8", "surrogatepass"))
    return size if size > MAX_FILE_BYTES else 0


def _short_tag(tag: str | None) -> str:
    if tag is None:  # ruamel's Node.tag is Optional; the composer always resolves one
        return "(no tag)"
    return "!!" + tag[len(_CORE):] if tag.startswith(_CORE) else tag


def read_yaml(text: str, file: str) -> tuple[YValue | None, list[MissionError]]:
    """Compose `text` safely into positioned values; returns (document or None, errors)."""
    size = oversized(text)
    if size:
        return None, [MissionError(file, 1, 1, f"the text is larger than {kib(MAX_FILE_BYTES)} ({size} bytes), "
                                   "the limit for a mission")]
    deep = _flow_too_deep(text)
    if deep:
        return None, [MissionError(file, *deep, f"the document is nested deeper than {MAX_DEPTH} levels")]
    yaml = YAML(typ="safe", pure=True)
    plain_nodes = compose_plain(text, yaml.resolver)
    yaml.Composer = _BoundedComposer
    try:
        nodes = plain_nodes if plain_nodes is not None else list(yaml.compose_all(io.StringIO(text)))
    except _Refused as exc:
        return None, [MissionError(file, *mark_position(exc.mark), exc.message)]
    except RecursionError:  # defensive: _BoundedComposer stops nesting long before
        return None, [MissionError(file, 1, 1, "the document is nested too deeply to read")]
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, column = mark_position(mark)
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
        for extra in nodes[1:]:
            converter.error(_pos(file, extra), "a mission file holds one YAML document; remove the extra '---' "
                            "document")
    except _TooBig:
        return None, converter.errors
    return document, converter.errors
