"""Plain mission YAML composed from libyaml's events: the same nodes as ruamel's, about 10x sooner.

ruamel's pure-Python scanner and parser spend about 11 ms on a 4 kB mission, most of what loading a
mission costs (a rerun loads one before its first tick). libyaml, through PyYAML's C binding (already a
dependency), parses the same text in well under a millisecond. Only its events are used: each node is
built as ruamel's composer builds it, with its tag resolved by ruamel's YAML 1.2 resolver (`on` and
`off` stay strings) and libyaml's start marks, which give the same lines and columns (an end mark can
differ at the end of the text; nothing reads end marks).

Only plain text takes this path: one document, no directives, tags, anchors, aliases or empty values
(`key:` with nothing after it: ruamel and libyaml place those differently), no tab, byte-order mark or
Unicode line separator, within the nesting and value bounds. Anything else (a syntax error, a bound
crossed, a text libyaml cannot take) returns None and the caller composes the text with ruamel, whose
verdict and messages stay the reference. `tests/mission/test_yaml_fast.py` holds the two paths to
identical nodes.
"""

from __future__ import annotations

import re
from typing import Any

import yaml as libyaml
from ruamel.yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from executive.mission.limits import MAX_DEPTH, MAX_VALUES

__all__ = ["compose_plain", "HAVE_LIBYAML"]

try:
    from yaml._yaml import CParser
except ImportError:  # PyYAML built without libyaml: every text goes to ruamel
    CParser = None

HAVE_LIBYAML = CParser is not None

_E = libyaml.events


_NOT_PLAIN_CHARACTERS = re.compile("[\t\x85\u2028\u2029\ufeff]")
"""Characters the two read differently: ruamel refuses tabs libyaml allows, libyaml breaks lines at NEL,
LS and PS (YAML 1.1), and they count a byte-order mark's column differently."""


class _NotPlain(Exception):
    """The text needs ruamel: a feature this path leaves out, or a bound crossed."""


def compose_plain(text: str, resolver: Any) -> list[Node] | None:
    """The text's one document as ruamel nodes, or None when it is not plain (ruamel must compose it).

    `resolver` is the ruamel loader's resolver (`YAML(typ="safe").resolver`), so tags resolve as ruamel's
    own composer would resolve them.
    """
    if CParser is None or _NOT_PLAIN_CHARACTERS.search(text):
        return None
    try:
        parser = CParser(text)
    except (libyaml.YAMLError, UnicodeError, ValueError, TypeError):
        return None
    try:
        return [_Composer(parser, resolver).document()]
    except (_NotPlain, libyaml.YAMLError, UnicodeError, ValueError):
        return None
    finally:
        parser.dispose()


class _Composer:
    """Events to nodes, as ruamel's Composer does for untagged, unanchored values."""

    def __init__(self, parser: Any, resolver: Any) -> None:
        self.parser = parser
        self.resolver = resolver
        self.nesting = 0
        self.values = 0

    def document(self) -> Node:
        self.expect(_E.StreamStartEvent)
        start = self.expect(_E.DocumentStartEvent)
        if start.version is not None or start.tags:
            raise _NotPlain("a directive")
        node = self.node(self.parser.get_event())
        self.expect(_E.DocumentEndEvent)
        self.expect(_E.StreamEndEvent)  # a second document is an error ruamel reports
        return node

    def expect(self, kind: type) -> Any:
        event = self.parser.get_event()
        if not isinstance(event, kind):
            raise _NotPlain(type(event).__name__)
        return event

    def node(self, event: Any) -> Node:
        if isinstance(event, _E.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise _NotPlain("an anchor or alias")
        if getattr(event, "tag", None) is not None:
            raise _NotPlain("a tag")
        self.values += 1
        if self.values > MAX_VALUES or self.nesting >= MAX_DEPTH:
            raise _NotPlain("a bound")
        if isinstance(event, _E.ScalarEvent):
            if not event.value and not event.style:
                raise _NotPlain("an empty value")  # ruamel places these elsewhere (the next token, the ':')
            tag = self.resolver.resolve(ScalarNode, event.value, event.implicit)
            style = event.style or None  # libyaml's plain style is '', ruamel's None
            return ScalarNode(tag, event.value, event.start_mark, event.end_mark, style=style)
        self.nesting += 1
        try:
            if isinstance(event, _E.SequenceStartEvent):
                return self.sequence(event)
            if isinstance(event, _E.MappingStartEvent):
                return self.mapping(event)
        finally:
            self.nesting -= 1
        raise _NotPlain(type(event).__name__)

    def sequence(self, start: Any) -> SequenceNode:
        tag = self.resolver.resolve(SequenceNode, None, start.implicit)
        node = SequenceNode(tag, [], start.start_mark, None, flow_style=start.flow_style)
        event = self.parser.get_event()
        while not isinstance(event, _E.SequenceEndEvent):
            node.value.append(self.node(event))
            event = self.parser.get_event()
        node.end_mark = event.end_mark
        return node

    def mapping(self, start: Any) -> MappingNode:
        tag = self.resolver.resolve(MappingNode, None, start.implicit)
        node = MappingNode(tag, [], start.start_mark, None, flow_style=start.flow_style)
        event = self.parser.get_event()
        while not isinstance(event, _E.MappingEndEvent):
            key = self.node(event)
            node.value.append((key, self.node(self.parser.get_event())))
            event = self.parser.get_event()
        node.end_mark = event.end_mark
        return node
