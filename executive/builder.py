"""Turn a validated mission tree (executive.mission.model.NodeSpec) into py_trees behaviours.

Skills are made by the behaviour class attached to their spec (skills.spec), composites and decorators by
their KindSpec's factory (executive.mission.kinds), a subtree call as a sequence of its one expanded body.
"""

from __future__ import annotations

import py_trees

import skills  # noqa: F401 - importing the package attaches every skill's behaviour class
from executive.mission.kinds import KINDS
from executive.mission.model import NodeSpec
from skills.context import ExecutiveContext
from skills.spec import SKILLS


class BuildError(RuntimeError):
    """A validated mission that still cannot be built (a skill without an implementation)."""


def build_tree(spec: NodeSpec, ctx: ExecutiveContext) -> py_trees.behaviour.Behaviour:
    node = _build(spec, ctx)
    return node


def _build(spec: NodeSpec, ctx: ExecutiveContext) -> py_trees.behaviour.Behaviour:
    name = spec.name or spec.kind
    kids = [_build(c, ctx) for c in spec.children]
    if spec.category == "skill":
        skill = SKILLS.get(spec.kind)
        if skill is None or skill.behaviour is None:
            raise BuildError(f"{spec.where}: skill '{spec.kind}' has no implementation")
        b: py_trees.behaviour.Behaviour = skill.behaviour(name, ctx, dict(spec.params), spec.where)
    elif spec.category == "subtree":
        b = py_trees.composites.Sequence(name=name, memory=True, children=kids)
    elif spec.kind in KINDS:
        b = KINDS[spec.kind].build(spec, kids, ctx)
    else:
        raise BuildError(f"{spec.where}: no builder for '{spec.kind}'")
    b.sk8o_kind = spec.kind  # type: ignore[attr-defined]
    b.sk8o_where = spec.where  # type: ignore[attr-defined]
    return b
