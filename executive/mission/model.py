"""The validated intermediate tree a mission file loads into.

Plain data, no py_trees: the executive's tree builder turns it into behaviours. Every node keeps the file,
line and column it came from so runtime errors can point back at the mission file.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

__all__ = ["NodeSpec", "Mission", "CATEGORIES"]

CATEGORIES = ("skill", "composite", "decorator", "subtree")


@dataclass(frozen=True)
class NodeSpec:
    """One node of a validated mission tree.

    kind: the skill name, composite/decorator kind, or subtree name.
    category: "skill", "composite", "decorator" or "subtree" (a call; its one child is the expanded body).
    params: resolved values with defaults filled in ($references substituted, points as {"x", "y"} in m).
    children: composites: in order; decorators: (child,); guard/while: (condition, child).
    """

    kind: str
    category: str
    name: str
    params: dict[str, Any]
    children: tuple["NodeSpec", ...]
    file: str
    line: int
    column: int

    def walk(self) -> Iterator["NodeSpec"]:
        """This node and all below it, depth first, in tick order."""
        yield self
        for child in self.children:
            yield from child.walk()

    @property
    def where(self) -> str:
        """`file:line:column`, for messages that point back at the mission file."""
        return f"{self.file}:{self.line}:{self.column}"


@dataclass(frozen=True)
class Mission:
    """A loaded mission: header, final parameter values (after --set), the tree.

    `world` is as written in the header; executive.mission.worlds.mission_world resolves it the way the
    simulator loads it. world_line and world_column say where it is written (0 when there is none).
    """

    name: str
    description: str
    world: str | None
    parameters: dict[str, Any]
    tree: NodeSpec
    file: str
    subtrees: tuple[str, ...] = field(default=())
    world_line: int = 0
    world_column: int = 0
