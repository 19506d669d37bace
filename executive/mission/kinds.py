"""The built-in tree node kinds a mission can use besides skills: composites and decorators.

Declared with the same `Param` as skills so the validator, the JSON Schema and `sk8o show` treat them
alike. `slots` names the child keys: composites take `children` (a list), decorators `child`, guards
`condition` + `child`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from skills.spec import CheckFn, Param

__all__ = ["KindSpec", "KINDS", "PARALLEL_POLICIES"]

PARALLEL_POLICIES = ("success_on_all", "success_on_one")


@dataclass(frozen=True)
class KindSpec:
    """A composite or decorator: its parameters, which child slots it has, and what it does."""

    name: str
    category: str  # "composite" or "decorator"
    params: tuple[Param, ...]
    slots: tuple[str, ...]
    doc: str
    check: CheckFn | None = None

    def param(self, name: str) -> Param | None:
        for param in self.params:
            if param.name == name:
                return param
        return None


def _check_rate(params: Mapping[str, Any]) -> list[str]:
    given = [key for key in ("frequency_hz", "period_s") if params.get(key) is not None]
    if len(given) != 1:
        return ["rate needs exactly one of 'frequency_hz' or 'period_s'"]
    return []


_KIND_LIST = [
    KindSpec("sequence", "composite", (), ("children",),
             "Tick children in order, resuming at the running one; FAILURE at the first failure, SUCCESS "
             "when all succeed (py_trees Sequence with memory)."),
    KindSpec("fallback", "composite", (), ("children",),
             "Tick children in order, resuming at the running one; SUCCESS at the first success, FAILURE "
             "when all fail (a selector, with memory)."),
    KindSpec("reactive_sequence", "composite", (), ("children",),
             "A sequence that starts from the first child every tick, so a running later child is halted "
             "the moment an earlier one fails (py_trees Sequence without memory)."),
    KindSpec("reactive_fallback", "composite", (), ("children",),
             "A fallback that starts from the first child every tick, so a running later child is halted "
             "the moment an earlier one succeeds (py_trees Selector without memory)."),
    KindSpec("parallel", "composite",
             (Param("policy", "str", default="success_on_all", choices=PARALLEL_POLICIES,
                    doc="SUCCESS when all children succeed, or when one does; FAILURE when any fails"),
              Param("synchronise", "bool", default=True,
                    doc="with success_on_all: do not re-tick children that already succeeded")),
             ("children",),
             "Tick all children every tick."),
    KindSpec("timeout", "decorator",
             (Param("duration_s", "float", unit="s", required=True, min=0.0, max=86400.0,
                    doc="FAILURE (child halted) when the child is still RUNNING after this long"),),
             ("child",), "Fail a child that runs too long."),
    KindSpec("retry", "decorator",
             (Param("attempts", "int", default=3, min=1, max=1000,
                    doc="tick the child again after a failure, up to this many attempts in all"),),
             ("child",), "Retry a failing child."),
    KindSpec("repeat", "decorator",
             (Param("count", "int", default=-1, min=-1, max=1_000_000,
                    doc="succeed after this many successes of the child (-1: forever); FAILURE on a failure"),),
             ("child",), "Repeat a succeeding child."),
    KindSpec("rate", "decorator",
             (Param("frequency_hz", "float", unit="Hz", min=0.001, max=15.0,
                    doc="tick the child at most this often"),
              Param("period_s", "float", unit="s", min=0.0667, max=3600.0,
                    doc="or: tick the child at most once per period"),),
             ("child",), "Tick a child at most at a given rate; between ticks it keeps its last status. On "
                         "skipped ticks the child produces nothing - a driving skill would send zero - so use it "
                         "for planning, checks and logs, not for follow_carrot or back_up.",
             check=_check_rate),
    KindSpec("recovery", "decorator",
             (Param("attempts", "int", default=3, min=1, max=100,
                    doc="tick the child at most this many times in all; FAILURE with the child's reason after "
                        "the last"),),
             ("child", "recovery"),
             "Nav2's recovery node: tick the child; when it fails and attempts remain, run the recovery "
             "branch to its end (whatever it returns), then start the child afresh."),
    KindSpec("guard", "decorator", (), ("condition", "child"),
             "Tick the condition every tick, before the child; the moment it is not SUCCESS the running "
             "child is halted and the guard returns the condition's status."),
    KindSpec("while", "decorator", (), ("condition", "child"), "Another name for guard."),
    KindSpec("invert", "decorator", (), ("child",), "Swap SUCCESS and FAILURE of the child."),
    KindSpec("force_success", "decorator", (), ("child",), "Report SUCCESS when the child fails."),
]

KINDS: dict[str, KindSpec] = {kind.name: kind for kind in _KIND_LIST}
