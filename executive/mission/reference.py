"""Markdown reference of every node kind and skill parameter, generated from the declarations.

docs/mission-language.md embeds it between markers; a test keeps the two in step, so the documented
units, defaults and ranges are the ones the validator enforces.
"""

from __future__ import annotations

import skills.catalogue  # noqa: F401  (registers the skills)
from executive.mission.kinds import KINDS
from skills.spec import SKILLS, Param

__all__ = ["BEGIN_MARK", "END_MARK", "reference_markdown"]

BEGIN_MARK = "<!-- BEGIN GENERATED REFERENCE (python3 -m executive.mission.reference) -->"
END_MARK = "<!-- END GENERATED REFERENCE -->"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _default(param: Param) -> str:
    if param.required:
        return "**required**"
    if param.default is None:
        return "-"
    if isinstance(param.default, bool):
        return "true" if param.default else "false"
    if isinstance(param.default, float):
        return f"{param.default:.4g}"
    return str(param.default)


def _table(params: tuple[Param, ...]) -> list[str]:
    if not params:
        return ["No parameters.", ""]
    rows = ["| parameter | type | default | doc |", "|---|---|---|---|"]
    for param in params:
        rows.append(f"| `{param.name}` | {_cell(param.describe())} | {_default(param)} | {_cell(param.doc)} |")
    return [*rows, ""]


def reference_markdown() -> str:
    """The reference section: composites and decorators, then skills, each with its parameter table."""
    out = [BEGIN_MARK, "", "### Composites and decorators", ""]
    for kind in KINDS.values():
        slots = ", ".join(f"`{slot}`" for slot in kind.slots)
        out += [f"#### `{kind.name}` ({kind.category}; {slots})", "", kind.doc, "", *_table(kind.params)]
    out += ["### Skills", ""]
    for spec in SKILLS.values():
        out += [f"#### `{spec.name}` ({spec.category})", "", spec.doc, "", *_table(spec.params)]
    out.append(END_MARK)
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(reference_markdown(), end="")
