"""Random mutations of valid missions never escape validation as a traceback: each either validates
cleanly or gives errors that carry a file, a line and a column inside the file."""

from __future__ import annotations

import io
import math
import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML

from executive.mission import MissionError, load_mission_text, validate_text
from executive.mission.kinds import KINDS
from skills.spec import SKILLS

ROOT = Path(__file__).resolve().parents[2]
SOURCES = [path.read_text(encoding="utf-8") for path in sorted((ROOT / "missions").glob("*.yaml"))]
SOURCES += [path.read_text(encoding="utf-8") for path in sorted((ROOT / "tests" / "mission" / "invalid").glob(
    "*.yaml"))][:6]
TOKENS = [":", "-", " ", "  ", "{", "}", "[", "]", "$", "$$", "!", "&a ", "*a", "#", "'", '"', "\t", "\n",
          "|", ">", "%", "@", "`", ",", "?", "<<: ", "---\n", "...\n", "!!python/object/apply:os.system ",
          "!!binary ", "!custom ", "$nope", "$goal.z", "1e999", "-1", "0x10", "null", "~", "yes", ".nan",
          "[]", "{}", "2001-01-01", "name: ", "children: ", "child: ", "sequence", "guard", "wait",
          "follow_carrot", "subtrees:\n  x:\n    tree: x\n", "\u00e9", "\x00", "\ufeff"]
NUMBER = re.compile(r"(?<![\w.])-?\d+(\.\d+)?(?![\w.])")
WORD = re.compile(r"[A-Za-z_]{3,}")


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from(SOURCES))
    for _ in range(draw(st.integers(1, 3))):
        lines = text.split("\n")
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "indent", "dedent", "insert", "replace",
                                   "number", "word", "truncate"]))
        row = draw(st.integers(0, max(len(lines) - 1, 0)))
        if op == "delete" and lines:
            del lines[row]
        elif op == "duplicate" and lines:
            lines.insert(row, lines[row])
        elif op == "swap" and len(lines) > 1:
            other = draw(st.integers(0, len(lines) - 1))
            lines[row], lines[other] = lines[other], lines[row]
        elif op == "indent":
            lines[row] = "  " + lines[row]
        elif op == "dedent":
            lines[row] = lines[row][2:] if lines[row].startswith("  ") else lines[row][1:]
        elif op in ("insert", "replace"):
            column = draw(st.integers(0, len(lines[row])))
            token = draw(st.sampled_from(TOKENS) | st.text(max_size=4))
            end = column + (1 if op == "replace" else 0)
            lines[row] = lines[row][:column] + token + lines[row][end:]
        elif op == "number":
            numbers = list(NUMBER.finditer(text))
            if numbers:
                match = draw(st.sampled_from(numbers))
                value = draw(st.sampled_from(["-1", "0", "1000", "0.26", "31", "1e9", "-0.5", "abc", "true",
                                              "[1, 2]", "{x: 1}", "", "3 m/s"]))
                text = text[:match.start()] + value + text[match.end():]
                continue
        elif op == "word":
            words = list(WORD.finditer(text))
            if words:
                match = draw(st.sampled_from(words))
                word = match.group()
                value = draw(st.sampled_from([word[:-1], word + "s", word[1:], word.upper(), "x", word + "_s",
                                              word.replace("_", "")]))
                text = text[:match.start()] + value + text[match.end():]
                continue
        elif op == "truncate":
            text = text[:draw(st.integers(0, len(text)))]
            continue
        text = "\n".join(lines)
    return text


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_mission_gives_positioned_errors_or_validates(text: str) -> None:
    errors = validate_text(text, "fuzz.yaml")
    line_count = text.count("\n") + 1
    for error in errors:
        assert isinstance(error, MissionError)
        assert error.file == "fuzz.yaml"
        assert 1 <= error.line <= line_count + 1
        assert error.column >= 1
        assert str(error).startswith(f"fuzz.yaml:{error.line}:{error.column}: error: ")
    if not errors:
        mission = load_mission_text(text, "fuzz.yaml")
        for node in mission.tree.walk():
            assert 1 <= node.line <= line_count
            for value in node.params.values():
                assert not (isinstance(value, float) and math.isnan(value))


_VOCAB = sorted({*KINDS, *SKILLS, *(p.name for s in SKILLS.values() for p in s.params),
                 *(p.name for k in KINDS.values() for p in k.params), "mission", "tree", "parameters",
                 "subtrees", "children", "child", "condition", "name", "type", "default", "x", "y", "go"})
_SCALARS = (st.none() | st.booleans() | st.integers(-5, 100) | st.floats()
            | st.sampled_from([*_VOCAB, "$go", "$goal.x", "$$", "$", "bfs", "float", "point2"])
            | st.text(max_size=5))
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4)
                       | st.dictionaries(st.sampled_from(_VOCAB) | st.text(max_size=3), inner, max_size=4),
                       max_leaves=25)
_DOCUMENTS = st.fixed_dictionaries(
    {"mission": st.just({"name": "m"}) | _VALUES, "tree": _VALUES},
    optional={"parameters": st.dictionaries(st.sampled_from(_VOCAB), _VALUES, max_size=3),
              "subtrees": st.dictionaries(st.sampled_from(["go", "x", "plan"]),
                                          st.fixed_dictionaries({"tree": _VALUES}, optional={"parameters": _VALUES}),
                                          max_size=2)})


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_DOCUMENTS)
def test_random_structured_mission_gives_positioned_errors_or_validates(document: dict) -> None:
    stream = io.StringIO()
    YAML(typ="safe", pure=True).dump(document, stream)
    for error in validate_text(stream.getvalue(), "fuzz.yaml"):
        assert isinstance(error, MissionError)
        assert error.line >= 1 and error.column >= 1
