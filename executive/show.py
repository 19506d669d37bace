"""Human views of a loaded mission: a unicode tree with parameters and blackboard ports, Graphviz dot,
PNG through `dot`; and the Markdown table of every skill's ports that docs/mission-language.md embeds."""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import skills.catalogue  # noqa: F401  (registers the skills and their ports)
from executive.mission.kinds import KINDS
from executive.mission.model import Mission, NodeSpec
from skills.keys import KEYS
from skills.spec import SKILLS

__all__ = ["GraphvizMissing", "GraphvizFailed", "PORTS_BEGIN_MARK", "PORTS_END_MARK", "format_params",
           "ports_lines", "ports_markdown", "render_tree", "to_dot", "write_png"]

_SYMBOLS = {
    "sequence": "→",
    "reactive_sequence": "⟳→",
    "fallback": "?",
    "reactive_fallback": "⟳?",
    "parallel": "⇉",
}


class GraphvizMissing(RuntimeError):
    """The `dot` program is not installed, so no PNG can be drawn."""


class GraphvizFailed(RuntimeError):
    """`dot` ran but could not draw the graph."""


def _value_text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, Mapping) and set(value) == {"x", "y"}:
        return f"({_value_text(value['x'])}, {_value_text(value['y'])})"
    if isinstance(value, list):
        return "[" + ", ".join(_value_text(item) for item in value) + "]"
    if isinstance(value, str):
        return repr(value) if (" " in value or not value) else value
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def format_params(params: Mapping[str, Any]) -> str:
    """`key=value` pairs, points as (x, y), floats without trailing zeros."""
    return " ".join(f"{key}={_value_text(value)}" for key, value in params.items())


def _label(node: NodeSpec) -> str:
    text = node.kind
    if node.category == "subtree":
        text = f"subtree {node.kind}"
    if node.name != node.kind:
        text += f' "{node.name}"'
    return text


def _slot_names(node: NodeSpec) -> list[str]:
    kind = KINDS.get(node.kind) if node.category == "decorator" else None
    if kind is not None and len(kind.slots) == len(node.children) > 1:
        return ["" if slot == "child" else f"{slot}: " for slot in kind.slots]
    return [""] * len(node.children)


def ports_lines(mission: Mission) -> list[str]:
    """One line per skill of the mission (tree order, each skill once): the blackboard keys it reads and
    writes, from its spec. The tree lines above them stay as they were."""
    names: list[str] = []
    for node in mission.tree.walk():
        if node.category == "skill" and node.kind in SKILLS and node.kind not in names:
            names.append(node.kind)
    if not names:
        return []
    width = max(len(name) for name in names)
    return ["blackboard ports:"] + [f"  {name:<{width}}  {SKILLS[name].ports_text()}" for name in names]


def render_tree(mission: Mission, show_lines: bool = False) -> str:
    """The tree as indented unicode lines, each node with its parameters (and file line if asked), then
    each skill's blackboard ports."""
    lines = [f"mission {mission.name}" + (f" - {mission.description}" if mission.description else "")]
    if mission.parameters:
        lines.append("parameters: " + format_params(mission.parameters))

    def visit(node: NodeSpec, prefix: str, tail: str, slot: str) -> None:
        params = format_params(node.params)
        where = f"  [line {node.line}]" if show_lines else ""
        lines.append(f"{prefix}{tail}{slot}{_label(node)}" + (f"  {params}" if params else "") + where)
        child_prefix = prefix + ("   " if tail == "└─ " else "│  " if tail else "")
        slots = _slot_names(node)
        for index, child in enumerate(node.children):
            last = index == len(node.children) - 1
            visit(child, child_prefix, "└─ " if last else "├─ ", slots[index])

    visit(mission.tree, "", "", "")
    lines += ports_lines(mission)
    return "\n".join(lines) + "\n"


PORTS_BEGIN_MARK = "<!-- BEGIN GENERATED PORTS (executive.show.ports_markdown) -->"
PORTS_END_MARK = "<!-- END GENERATED PORTS -->"


def ports_markdown() -> str:
    """The blackboard ports of every registered skill and the keys they name, as Markdown between markers.

    docs/mission-language.md embeds it after the generated reference; tests/executive/test_skill_ports.py
    keeps the two in step.
    """
    intro = ("Skills share state through the blackboard. Each skill declares the keys it reads and writes "
             "(`reads=`, `writes=` in `register_skill`, key names from `skills/keys.py`); while it runs, "
             "the blackboard refuses it any other key, so the mission fails with the skill's name and the "
             "key. The operator's goal command writes `goal` and `goal_source` outside any skill.")
    out = [PORTS_BEGIN_MARK, "", "### Blackboard ports", "", intro, "",
           "| skill | reads | writes |", "|---|---|---|"]
    for spec in SKILLS.values():
        if spec.declares_ports:
            reads = ", ".join(f"`{key}`" for key in spec.reads or ()) or "-"
            writes = ", ".join(f"`{key}`" for key in spec.writes or ()) or "-"
        else:
            reads = writes = "not declared"
        out.append(f"| `{spec.name}` | {reads} | {writes} |")
    out += ["", "| key | value |", "|---|---|"]
    out += [f"| `{key}` | {doc} |" for key, doc in KEYS.items()]
    out += ["", PORTS_END_MARK]
    return "\n".join(out) + "\n"


def _dot_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def to_dot(mission: Mission) -> str:
    """Graphviz dot text of the tree: composites as boxes, decorators as hexagons, skills as ellipses."""
    out = [
        "digraph mission {",
        f'  label="{_dot_escape(mission.name)}"; labelloc=t; fontname="Helvetica";',
        '  node [fontname="Helvetica", fontsize=11]; edge [arrowsize=0.6];',
    ]
    counter = 0

    def visit(node: NodeSpec) -> str:
        nonlocal counter
        node_id = f"n{counter}"
        counter += 1
        title = _label(node)
        if node.kind in _SYMBOLS:
            title = f"{_SYMBOLS[node.kind]} {title}"
        params = "\n".join(f"{key}={_value_text(value)}" for key, value in node.params.items())
        label = title + (f"\n{params}" if params else "")
        shape = {"composite": "box", "decorator": "hexagon", "subtree": "folder"}.get(node.category, "ellipse")
        style = ', style="rounded"' if node.category == "composite" else ""
        out.append(f'  {node_id} [label="{_dot_escape(label)}", shape={shape}{style}];')
        slots = _slot_names(node)
        for index, child in enumerate(node.children):
            child_id = visit(child)
            edge_label = slots[index].rstrip(": ")
            attrs = f' [label="{edge_label}", style=dashed]' if edge_label else ""
            out.append(f"  {node_id} -> {child_id}{attrs};")
        return node_id

    visit(mission.tree)
    out.append("}")
    return "\n".join(out) + "\n"


def write_png(dot_text: str, path: str | Path) -> None:
    """Draw dot text to a PNG file with Graphviz; GraphvizMissing when `dot` is not installed."""
    dot = shutil.which("dot")
    if dot is None:
        raise GraphvizMissing("cannot write a PNG: the Graphviz program 'dot' is not installed "
                              "(apt-get install graphviz); write the graph with --dot FILE and draw it "
                              "elsewhere, or paste it into any Graphviz viewer")
    result = subprocess.run([dot, "-Tpng", "-o", str(path)], input=dot_text.encode(), capture_output=True,
                            check=False)
    if result.returncode != 0:
        raise GraphvizFailed(f"dot failed ({result.returncode}): {result.stderr.decode(errors='replace')}")
