"""Plain mission YAML composed from libyaml's events gives exactly ruamel's nodes, and nothing else takes that path.

Each comparison composes the same text both ways and compares every node: its kind, tag, value, style,
flow style and the line and column where it starts (the reader reads no end marks). A text the fast
path takes must be one ruamel composes too; a text it refuses goes to ruamel, so errors stay ruamel's.
"""

from __future__ import annotations

import copy
import io
from pathlib import Path
from typing import Any

import pytest
import yaml as libyaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML
from ruamel.yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from executive.mission import load_mission_text
from executive.mission.yamlfast import HAVE_LIBYAML, compose_plain
from executive.mission.yamlsource import plain, read_yaml
from tests.mission.test_mission_fuzz import mutated

pytestmark = pytest.mark.skipif(not HAVE_LIBYAML, reason="PyYAML without libyaml: every text goes to ruamel")

ROOT = Path(__file__).resolve().parents[2]
YAML_FILES = sorted(path for folder in ("missions", "scenarios", "tests", "sim", "robot", "deploy", "docs")
                    for path in (ROOT / folder).rglob("*.yaml"))


def _ruamel_nodes(text: str) -> list[Node] | None:
    try:
        return list(YAML(typ="safe", pure=True).compose_all(io.StringIO(text)))
    except Exception:  # noqa: BLE001 - any ruamel refusal is "ruamel does not compose it"
        return None


def _shape(node: Node) -> Any:
    """Everything of a node the mission reader can see, children included."""
    marks = (node.start_mark.line, node.start_mark.column)
    if isinstance(node, ScalarNode):
        return ("scalar", node.tag, node.value, node.style, marks)
    if isinstance(node, SequenceNode):
        return ("seq", node.tag, node.flow_style, marks, [_shape(child) for child in node.value])
    assert isinstance(node, MappingNode)
    return ("map", node.tag, node.flow_style, marks, [(_shape(k), _shape(v)) for k, v in node.value])


def _fast(text: str) -> list[Node] | None:
    return compose_plain(text, YAML(typ="safe", pure=True).resolver)


def assert_same_or_refused(text: str) -> bool:
    """True when the fast path took the text (and gave ruamel's nodes exactly)."""
    fast = _fast(text)
    if fast is None:
        return False
    reference = _ruamel_nodes(text)
    assert reference is not None, f"the fast path took a text ruamel refuses: {text!r}"
    assert [_shape(node) for node in fast] == [_shape(node) for node in reference if node is not None]
    return True


def test_every_yaml_file_in_the_repository_composes_as_ruamel_composes_it() -> None:
    taken = [path for path in YAML_FILES if assert_same_or_refused(path.read_text(encoding="utf-8"))]
    missions = sorted((ROOT / "missions").glob("*.yaml"))
    assert missions and set(missions) <= set(taken), "every shipped mission is plain YAML and takes the fast path"
    assert len(taken) > 50


@pytest.mark.parametrize("text", [
    "a: &x 1\nb: *x\n",                    # anchors and aliases
    "a: !!str 1\n",                        # a tag
    "a: !custom x\n",
    "%YAML 1.1\n---\na: on\n",             # a directive (YAML 1.1 booleans)
    "a: 1\n---\nb: 2\n",                   # two documents
    "a: [1, 2\n",                          # syntax errors
    "a: 1\n b: 2\n",
    "a:\tb\n\t- c\n",
    "[" * 250 + "]" * 250,                 # past the nesting bound
    "- " + "x, " * 20_000,                  # one scalar: plain
    "[" + "1, " * 10_001 + "1]",           # past the value bound
    "a: '\ud800'\n",                       # a lone surrogate (from a command line's bytes)
    "",                                    # no document at all
    "mission:\ntree: x\n",                 # empty values: ruamel and libyaml place them differently
    "a: {b: }\n",
    "- a:\n- b\n",
    "a: x\ty\n",                           # characters the two read differently
    "a: |\n  x\x85\nb: 1\n",
    "# \u2028\na: 1\n",
    "b\ufeff: 1\n",
])
def test_unusual_text_is_left_to_ruamel(text: str) -> None:
    if text.startswith("- x"):
        assert assert_same_or_refused(text)
        return
    assert _fast(text) is None


def test_yaml_1_2_semantics_hold_on_the_fast_path() -> None:
    text = ("a: on\nb: off\nc: yes\nd: no\ne: 010\nf: 0o17\ng: 0x1F\nh: 1_000\ni: .inf\nj: ~\nk: ''\n"
            "l: 1e3\nm: 2001-01-01\nn: 1:30\no: \"true\"\np: True\nq: null\nr: -.5\ns: +1\n")
    assert assert_same_or_refused(text)
    document, errors = read_yaml(text, "x.yaml")
    assert document is not None
    values = plain(document)
    reference = YAML(typ="safe", pure=True).load(text)
    for key, value in values.items():  # dates are not mission scalars: the reader rejects them either way
        if key != "m":
            assert value == reference[key] and type(value) is type(reference[key]), key
    assert values["a"] == "on" and values["c"] == "yes" and values["e"] == 10 and values["f"] == 15


def test_a_shipped_mission_loads_without_ruamel_composing_it(monkeypatch: pytest.MonkeyPatch) -> None:
    text = (ROOT / "missions" / "reach_goal.yaml").read_text(encoding="utf-8")
    reference = load_mission_text(text, "reach_goal.yaml")

    def refuse(*_: Any, **__: Any) -> Any:
        raise AssertionError("ruamel composed a plain mission")

    monkeypatch.setattr(YAML, "compose_all", refuse)
    mission = load_mission_text(text, "reach_goal.yaml")
    assert [(n.kind, n.line, n.column, n.params) for n in mission.tree.walk()] == \
        [(n.kind, n.line, n.column, n.params) for n in reference.tree.walk()]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_missions_compose_as_ruamel_composes_them(text: str) -> None:
    assert_same_or_refused(text)


_SCALARS = (st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False)
            | st.sampled_from(["on", "off", "yes", "No", "0o17", "010", "0x1F", "1_000", ".inf", "~", "", "null",
                               "- x", "a: b", "#c", "x #c", "1:30", "2001-01-01", "é", "\u4e2d文", "'", '"', "\\"])
            | st.text(max_size=8))
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4)
                       | st.dictionaries(st.text(max_size=6), inner, max_size=4), max_leaves=30)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_VALUES, st.sampled_from([None, True, False]), st.integers(2, 6), st.integers(20, 200),
       st.booleans())
def test_dumped_values_compose_as_ruamel_composes_them(value: Any, flow: bool | None, indent: int, width: int,
                                                       unicode: bool) -> None:
    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = flow
    yaml.indent(mapping=indent, sequence=indent + 2, offset=indent)
    yaml.width = width
    yaml.allow_unicode = unicode
    stream = io.StringIO()
    yaml.dump({"mission": value, "tree": [copy.deepcopy(value)]}, stream)  # a shared value gets an anchor
    text = stream.getvalue()
    if assert_same_or_refused(text) or any(char in text for char in "\t\x85\u2028\u2029\ufeff"):
        return
    with pytest.raises(libyaml.YAMLError):  # plain YAML is left to ruamel only when libyaml cannot parse it
        list(libyaml.compose_all(text, Loader=libyaml.CSafeLoader))
