"""Turn a validated mission tree (executive.mission.model.NodeSpec) into py_trees behaviours."""

from __future__ import annotations

import py_trees
from py_trees.common import ParallelPolicy

import skills  # noqa: F401 - importing the package attaches every skill's behaviour class
from executive.behaviours import ClockTimeout, Guard, Rate, Recovery
from skills.context import ExecutiveContext
from executive.mission.model import NodeSpec
from skills.spec import SKILLS


class BuildError(RuntimeError):
    """A validated mission that still cannot be built (a skill without an implementation)."""


def build_tree(spec: NodeSpec, ctx: ExecutiveContext) -> py_trees.behaviour.Behaviour:
    node = _build(spec, ctx)
    return node


def _build(spec: NodeSpec, ctx: ExecutiveContext) -> py_trees.behaviour.Behaviour:
    name = spec.name or spec.kind
    kids = [_build(c, ctx) for c in spec.children]
    p = spec.params
    if spec.category == "skill":
        skill = SKILLS.get(spec.kind)
        if skill is None or skill.behaviour is None:
            raise BuildError(f"{spec.where}: skill '{spec.kind}' has no implementation")
        b = skill.behaviour(name, ctx, dict(p), spec.where)
    elif spec.category == "subtree":
        b = py_trees.composites.Sequence(name=name, memory=True, children=kids)
    elif spec.kind == "sequence":
        b = py_trees.composites.Sequence(name=name, memory=True, children=kids)
    elif spec.kind == "reactive_sequence":
        b = py_trees.composites.Sequence(name=name, memory=False, children=kids)
    elif spec.kind == "fallback":
        b = py_trees.composites.Selector(name=name, memory=True, children=kids)
    elif spec.kind == "reactive_fallback":
        b = py_trees.composites.Selector(name=name, memory=False, children=kids)
    elif spec.kind == "parallel":
        policy = (ParallelPolicy.SuccessOnOne() if p.get("policy") == "success_on_one"
                  else ParallelPolicy.SuccessOnAll(synchronise=bool(p.get("synchronise", True))))
        b = py_trees.composites.Parallel(name=name, policy=policy, children=kids)
    elif spec.kind == "timeout":
        b = ClockTimeout(name, kids[0], ctx, float(p["duration_s"]))
    elif spec.kind == "retry":
        b = py_trees.decorators.Retry(name=name, child=kids[0], num_failures=int(p.get("attempts", 3)))
    elif spec.kind == "repeat":
        b = py_trees.decorators.Repeat(name=name, child=kids[0], num_success=int(p.get("count", -1)))
    elif spec.kind == "rate":
        period_s = p.get("period_s") or 1.0 / float(p["frequency_hz"])
        b = Rate(name, kids[0], ctx, float(period_s))
    elif spec.kind == "recovery":
        b = Recovery(name, kids[0], kids[1], int(p.get("attempts", 3)))
    elif spec.kind in ("guard", "while"):
        b = Guard(name, kids[0], kids[1])
    elif spec.kind == "invert":
        b = py_trees.decorators.Inverter(name=name, child=kids[0])
    elif spec.kind == "force_success":
        b = py_trees.decorators.FailureIsSuccess(name=name, child=kids[0])
    else:
        raise BuildError(f"{spec.where}: no builder for '{spec.kind}'")
    b.sk8o_kind = spec.kind  # type: ignore[attr-defined]
    b.sk8o_where = spec.where  # type: ignore[attr-defined]
    return b
