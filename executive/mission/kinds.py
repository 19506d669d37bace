"""The built-in tree node kinds a mission can use besides skills: composites and decorators.

Declared with the same `Param` as skills so the validator, the JSON Schema and `sk8o show` treat them
alike. `slots` names the child keys: composites take `children` (a list), decorators `child`, guards
`condition` + `child`. `factory` makes the py_trees behaviour (executive.builder calls `build`), so what a
kind does and its defaults are declared once, here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import ParallelPolicy

from executive.behaviours import ClockTimeout, Guard, Rate, Recovery
from executive.mission.model import NodeSpec
from skills.context import ExecutiveContext
from skills.spec import CheckFn, Param

__all__ = ["KindSpec", "KINDS", "PARALLEL_POLICIES", "Factory"]

PARALLEL_POLICIES = ("success_on_all", "success_on_one")

Behaviour = py_trees.behaviour.Behaviour
Params = Mapping[str, Any]
Factory = Callable[[str, Params, list[Behaviour], ExecutiveContext], Behaviour]
"""(display name, parameters with their defaults, child behaviours in slot order, context) -> the behaviour."""


@dataclass(frozen=True)
class KindSpec:
    """A composite or decorator: its parameters, which child slots it has, what it does, how it is made."""

    name: str
    category: str  # "composite" or "decorator"
    params: tuple[Param, ...]
    slots: tuple[str, ...]
    doc: str
    factory: Factory
    check: CheckFn | None = None

    def param(self, name: str) -> Param | None:
        for param in self.params:
            if param.name == name:
                return param
        return None

    def build(self, node: NodeSpec, children: Sequence[Behaviour], ctx: ExecutiveContext) -> Behaviour:
        """The py_trees behaviour of `node` (a node of this kind) over its built `children`.

        The factory gets every parameter that has a default, with the node's values over them.
        """
        params = {param.name: param.default for param in self.params if param.default is not None}
        params.update(node.params)
        return self.factory(node.name or node.kind, params, list(children), ctx)


def _check_rate(params: Mapping[str, Any]) -> list[str]:
    given = [key for key in ("frequency_hz", "period_s") if params.get(key) is not None]
    if len(given) != 1:
        return ["rate needs exactly one of 'frequency_hz' or 'period_s'"]
    return []


# -- factories: (name, params, children, ctx) -> behaviour ------------------------------------------
def _composite(cls: type[py_trees.composites.Sequence] | type[py_trees.composites.Selector],
               memory: bool) -> Factory:
    """A py_trees Sequence or Selector of the children, resuming at the running child (memory) or not."""
    def make(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
        return cls(name=name, memory=memory, children=kids)
    return make


def _decorator(cls: type[py_trees.decorators.Decorator]) -> Factory:
    """A py_trees decorator without parameters around the one child."""
    def make(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
        return cls(name=name, child=kids[0])
    return make


def _parallel(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    policy = (ParallelPolicy.SuccessOnOne() if p["policy"] == "success_on_one"
              else ParallelPolicy.SuccessOnAll(synchronise=bool(p["synchronise"])))
    return py_trees.composites.Parallel(name=name, policy=policy, children=kids)


def _timeout(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    return ClockTimeout(name, kids[0], ctx, float(p["duration_s"]))


def _retry(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    return py_trees.decorators.Retry(name=name, child=kids[0], num_failures=int(p["attempts"]))


def _repeat(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    return py_trees.decorators.Repeat(name=name, child=kids[0], num_success=int(p["count"]))


def _rate(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    period_s = p.get("period_s") or 1.0 / float(p["frequency_hz"])  # exactly one is given (_check_rate)
    return Rate(name, kids[0], ctx, float(period_s))


def _recovery(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    return Recovery(name, kids[0], kids[1], int(p["attempts"]))


def _guard(name: str, p: Params, kids: list[Behaviour], ctx: ExecutiveContext) -> Behaviour:
    return Guard(name, kids[0], kids[1])  # (condition, child)


_KIND_LIST = [
    KindSpec("sequence", "composite", (), ("children",),
             "Tick children in order, resuming at the running one; FAILURE at the first failure, SUCCESS "
             "when all succeed (py_trees Sequence with memory).",
             factory=_composite(py_trees.composites.Sequence, memory=True)),
    KindSpec("fallback", "composite", (), ("children",),
             "Tick children in order, resuming at the running one; SUCCESS at the first success, FAILURE "
             "when all fail (a selector, with memory).",
             factory=_composite(py_trees.composites.Selector, memory=True)),
    KindSpec("reactive_sequence", "composite", (), ("children",),
             "A sequence that starts from the first child every tick, so a running later child is halted "
             "the moment an earlier one fails (py_trees Sequence without memory).",
             factory=_composite(py_trees.composites.Sequence, memory=False)),
    KindSpec("reactive_fallback", "composite", (), ("children",),
             "A fallback that starts from the first child every tick, so a running later child is halted "
             "the moment an earlier one succeeds (py_trees Selector without memory).",
             factory=_composite(py_trees.composites.Selector, memory=False)),
    KindSpec("parallel", "composite",
             (Param("policy", "str", default="success_on_all", choices=PARALLEL_POLICIES,
                    doc="SUCCESS when all children succeed, or when one does; FAILURE when any fails"),
              Param("synchronise", "bool", default=True,
                    doc="with success_on_all: do not re-tick children that already succeeded")),
             ("children",),
             "Tick all children every tick.", factory=_parallel),
    KindSpec("timeout", "decorator",
             (Param("duration_s", "float", unit="s", required=True, min=0.0, max=86400.0,
                    doc="FAILURE (child halted) when the child is still RUNNING after this long"),),
             ("child",), "Fail a child that runs too long.", factory=_timeout),
    KindSpec("retry", "decorator",
             (Param("attempts", "int", default=3, min=1, max=1000,
                    doc="tick the child again after a failure, up to this many attempts in all"),),
             ("child",), "Retry a failing child.", factory=_retry),
    KindSpec("repeat", "decorator",
             (Param("count", "int", default=-1, min=-1, max=1_000_000,
                    doc="succeed after this many successes of the child (-1: forever); FAILURE on a failure"),),
             ("child",), "Repeat a succeeding child.", factory=_repeat),
    KindSpec("rate", "decorator",
             (Param("frequency_hz", "float", unit="Hz", min=0.001, max=15.0,
                    doc="tick the child at most this often"),
              Param("period_s", "float", unit="s", min=0.0667, max=3600.0,
                    doc="or: tick the child at most once per period"),),
             ("child",), "Tick a child at most at a given rate; between ticks it keeps its last status. On "
                         "skipped ticks the child produces nothing - a driving skill would send zero - so use it "
                         "for planning, checks and logs, not for follow_carrot or back_up.",
             factory=_rate, check=_check_rate),
    KindSpec("recovery", "decorator",
             (Param("attempts", "int", default=3, min=1, max=100,
                    doc="tick the child at most this many times in all; FAILURE with the child's reason after "
                        "the last"),),
             ("child", "recovery"),
             "Nav2's recovery node: tick the child; when it fails and attempts remain, run the recovery "
             "branch to its end (whatever it returns), then start the child afresh.", factory=_recovery),
    KindSpec("guard", "decorator", (), ("condition", "child"),
             "Tick the condition every tick, before the child; the moment it is not SUCCESS the running "
             "child is halted and the guard returns the condition's status.", factory=_guard),
    KindSpec("while", "decorator", (), ("condition", "child"), "Another name for guard.", factory=_guard),
    KindSpec("invert", "decorator", (), ("child",), "Swap SUCCESS and FAILURE of the child.",
             factory=_decorator(py_trees.decorators.Inverter)),
    KindSpec("force_success", "decorator", (), ("child",), "Report SUCCESS when the child fails.",
             factory=_decorator(py_trees.decorators.FailureIsSuccess)),
]

KINDS: dict[str, KindSpec] = {kind.name: kind for kind in _KIND_LIST}
