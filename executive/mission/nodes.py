"""Tree nodes: each one checked against its kind (a composite, a decorator, a skill or a subtree call) and
its parameters against their declarations, building the validated NodeSpec tree.

A subtree call expands the subtree's tree with the call's arguments in scope; errors inside it say which
call led to them. Every node built is counted against the bounds (executive.mission.budget).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from executive.mission.bindings import INVALID, SUFFIX_TO_UNIT, Binding, Unbound, contains_unbound, normalise, show
from executive.mission.budget import Budget
from executive.mission.declarations import Subtree
from executive.mission.errors import MissionError, clip, listing, nearest
from executive.mission.kinds import KINDS, KindSpec
from executive.mission.model import NodeSpec
from executive.mission.references import Resolver
from executive.mission.report import Report
from executive.mission.yamlsource import Pos, YMap, YScalar, YSeq, YValue
from skills.spec import SKILLS, Param, SkillSpec, check_value

__all__ = ["NodeChecker"]

Scope = Mapping[str, Binding]


class NodeChecker:
    """Checks and builds tree nodes of one mission: its `subtrees`, with `parameters` (the mission's own,
    after --set) in scope in every subtree body."""

    def __init__(self, report: Report, budget: Budget, subtrees: Mapping[str, Subtree],
                 parameters: Mapping[str, Binding]) -> None:
        self.report = report
        self.budget = budget
        self.subtrees = subtrees
        self.parameters = parameters
        self.references = Resolver(report, budget)

    def tree(self, value: YValue) -> NodeSpec | None:
        """The mission's tree, with its parameters in scope (None after an error)."""
        self.budget.start_expansion("the tree")
        return self.node(value, dict(self.parameters), ())

    def subtree_definition(self, subtree: Subtree) -> None:
        """Check a subtree's tree on its own, its parameters Unbound unless they have defaults."""
        if subtree.tree is None:
            return
        scope = dict(self.parameters)
        scope.update(subtree.params)
        self.budget.start_expansion(f"subtree '{subtree.name}'")
        self.node(subtree.tree, scope, (subtree.name,))

    def all_kinds(self) -> list[str]:
        return [*KINDS, *SKILLS, *self.subtrees]

    def node(self, value: YValue, scope: Scope, stack: tuple[str, ...]) -> NodeSpec | None:
        """The node built from `value`, counted against the bounds on size and depth (None after an error)."""
        try:
            self.budget.enter(value.pos)
            return self.build(value, scope, stack)
        finally:
            self.budget.leave()

    def build(self, value: YValue, scope: Scope, stack: tuple[str, ...]) -> NodeSpec | None:
        if isinstance(value, YScalar) and isinstance(value.value, str):
            kind, body, pos = value.value, None, value.pos
        elif isinstance(value, YMap) and len(value.order) == 1:
            kind = value.order[0]
            body, pos = value.values[kind], value.keys[kind]
        elif isinstance(value, YMap):
            kinds = set(self.all_kinds())
            known = [key for key in value.order if key in kinds]
            hint = (f"; '{known[0]}' looks like a node kind, so the other keys may need to be indented "
                    "under it") if known and value.order else ""
            got = listing(clip(key) for key in value.order) if value.order else "an empty mapping"
            self.report.error(value.pos, f"a tree node is a mapping with exactly one key, the node kind; got {got}"
                              f"{hint}", expected="e.g. 'follow_carrot: {max_speed_mps: 0.2}'")
            return None
        else:
            got = "a list" if isinstance(value, YSeq) else repr(value.value)
            self.report.error(value.pos, f"expected a tree node, got {got}",
                              expected="a skill, composite, decorator or subtree name, e.g. 'sequence: [...]'")
            return None
        if isinstance(body, YScalar) and body.rejected:
            return None  # its error is already reported
        if kind in KINDS:
            spec = KINDS[kind]
            if spec.category == "composite":
                return self.composite(spec, body, pos, scope, stack)
            return self.decorator(spec, body, pos, scope, stack)
        if kind in SKILLS:
            return self.skill(SKILLS[kind], body, pos, scope)
        if kind in self.subtrees:
            return self.subtree_call(self.subtrees[kind], body, pos, scope, stack)
        self.report.error(pos, f"unknown node kind '{clip(kind)}'", key=kind,
                          expected="a skill (" + ", ".join(SKILLS) + "), a composite or decorator ("
                          + ", ".join(KINDS) + ")" + (", or a subtree (" + listing(self.subtrees) + ")"
                                                      if self.subtrees else ""),
                          suggestion=nearest(kind, self.all_kinds()))
        return None

    # -- what every node has: a display name and parameters ---------------------------------------
    def display_name(self, body: YValue | None, default: str) -> str:
        if isinstance(body, YMap) and "name" in body.values:
            item = body.values["name"]
            if isinstance(item, YScalar) and isinstance(item.value, str) and item.value.strip():
                return item.value
            if isinstance(item, YScalar) and item.rejected:
                return default  # its error is already reported
            self.report.error(item.pos, "a node's 'name' must be a non-empty string", key="name")
        return default

    def params(self, owner: str, specs: Sequence[Param], body: YMap | None, pos: Pos,
               scope: Scope, slots: Sequence[str] = ()) -> dict[str, Any] | None:
        """Check a node's parameters; returns resolved values with defaults, or None after an error."""
        ok = True
        values: dict[str, Any] = {}
        by_name = {param.name: param for param in specs}
        given = body.items() if body is not None else []
        for key, key_pos, item in given:
            if key == "name" or key in slots:
                continue
            param = by_name.get(key)
            if param is None:
                self.unknown_param(owner, key, key_pos, specs, slots)
                ok = False
                continue
            resolved = self.references.resolve(item, scope)
            if resolved is INVALID:
                ok = False
                continue
            if not self.value_ok(owner, param, resolved, item):
                ok = False
                continue
            values[key] = resolved if contains_unbound(resolved) else normalise(param, resolved)
        for param in specs:
            if param.name in values or (body is not None and param.name in body.values):
                continue
            if param.required:
                self.report.error(pos, f"{owner} is missing the required parameter '{param.name}'", key=param.name,
                                  expected=f"{param.name}: {param.describe()}")
                ok = False
            elif param.default is not None:
                values[param.name] = param.default
        if not ok:
            return None
        return {param.name: values[param.name] for param in specs if param.name in values}

    def unknown_param(self, owner: str, key: str, pos: Pos, specs: Sequence[Param],
                      slots: Sequence[str]) -> None:
        names = [param.name for param in specs]
        valid = [*names, "name", *slots]
        stem_match = [param for param in specs if param.unit and param.stem != param.name
                      and (key == param.stem or key.rsplit("_", 1)[0] == param.stem)]
        if stem_match:
            param = stem_match[0]
            suffix = key[len(param.stem) + 1:]
            unit = SUFFIX_TO_UNIT.get("_" + suffix, "")
            said = f" in {unit}" if unit else f" in '{suffix}'" if suffix else " without a unit"
            self.report.error(pos, f"wrong unit: '{key}' gives {param.stem}{said}, but {owner} takes it in "
                              f"{param.unit} as '{param.name}'", key=key,
                              expected=f"{param.name}: {param.describe()}", suggestion=param.name)
            return
        self.report.unknown_key(key, pos, owner, valid)

    def value_ok(self, owner: str, param: Param, value: Any, item: YValue) -> bool:
        source = ""
        if isinstance(item, YScalar) and isinstance(item.value, str) and item.value.startswith("$"):
            source = f" ({item.value} = {show(value)})"
        if isinstance(value, Unbound):
            declared, wanted = value.param.type, param.type
            if declared == wanted or (declared == "int" and wanted == "float"):
                return True
            ref = item.value if isinstance(item, YScalar) else show(value)  # always a `$name` scalar
            self.report.error(item.pos, f"{owner} parameter '{param.name}': {ref} is a {declared}, "
                              f"expected {wanted}", key=param.name, expected=param.describe())
            return False
        if contains_unbound(value):
            return True
        problem = check_value(param, value)
        if problem:
            self.report.error(item.pos, f"{owner} parameter '{param.name}': {clip(problem, 300)}{source}",
                              key=param.name, expected=param.describe())
            return False
        return True

    # -- the four categories of node ----------------------------------------------------------------
    def skill(self, spec: SkillSpec, body: YValue | None, pos: Pos, scope: Scope) -> NodeSpec | None:
        owner = f"skill {spec.name}"
        if body is not None and not isinstance(body, YMap):
            if isinstance(body, YScalar) and body.value is None:
                body = None
            else:
                self.report.error(body.pos, f"the parameters of {owner} must be a mapping", key=spec.name,
                                  expected=", ".join(p.name for p in spec.params) or "no parameters ({})")
                return None
        name = self.display_name(body, spec.name)
        values = self.params(owner, spec.params, body, pos, scope)
        if values is None:
            return None
        if spec.check is not None and not contains_unbound(values):
            problems = spec.check(values)
            for problem in problems:
                self.report.error(pos, f"{owner}: {problem}", key=spec.name)
            if problems:
                return None
        return NodeSpec(spec.name, "skill", name, values, (), pos.file, pos.line, pos.column)

    def composite(self, kind: KindSpec, body: YValue | None, pos: Pos, scope: Scope,
                  stack: tuple[str, ...]) -> NodeSpec | None:
        owner = kind.name
        mapping: YMap | None = None
        if body is None or (isinstance(body, YScalar) and body.value is None):
            children_value: YValue | None = None
        elif isinstance(body, YSeq):
            children_value = body
        elif isinstance(body, YMap):
            mapping = body
            children_value = body.values.get("children")
            if children_value is None:
                self.report.error(pos, f"{owner} has no 'children'", key="children",
                                  expected="children: a list of nodes")
        else:
            self.report.error(body.pos, f"{owner} takes a list of child nodes", key=owner,
                              expected=f"{owner}: [node, ...] or {owner}: {{children: [...]}}")
            return None
        name = self.display_name(mapping, owner)
        values = self.params(owner, kind.params, mapping, pos, scope, kind.slots)
        if children_value is None:
            if mapping is None:
                self.report.error(pos, f"empty composite: {owner} has no children", key=owner,
                                  expected="at least one child node")
            return None
        if not isinstance(children_value, YSeq):
            self.report.error(children_value.pos, f"the children of {owner} must be a list", key="children",
                              expected="- node\n- node")
            return None
        if not children_value.items:
            self.report.error(children_value.pos if mapping is not None else pos,
                              f"empty composite: {owner} has no children", key=owner,
                              expected="at least one child node")
            return None
        children = [self.node(item, scope, stack) for item in children_value.items]
        if values is None or any(child is None for child in children):
            return None
        return NodeSpec(owner, "composite", name, values, tuple(c for c in children if c is not None),
                        pos.file, pos.line, pos.column)

    def decorator(self, kind: KindSpec, body: YValue | None, pos: Pos, scope: Scope,
                  stack: tuple[str, ...]) -> NodeSpec | None:
        owner = kind.name
        slots_text = ", ".join(kind.slots)
        if not isinstance(body, YMap):
            self.report.error(body.pos if body is not None else pos, f"{owner} takes a mapping with {slots_text}",
                              key=owner, expected=f"{owner}: {{{', '.join(p.name + ': ...' for p in kind.params)}"
                              f"{', ' if kind.params else ''}{', '.join(s + ': node' for s in kind.slots)}}}")
            return None
        name = self.display_name(body, owner)
        values = self.params(owner, kind.params, body, pos, scope, kind.slots)
        children: list[NodeSpec | None] = []
        for slot in kind.slots:
            item = body.values.get(slot)
            if item is None:
                self.report.error(pos, f"{owner} has no '{slot}'", key=slot, expected=f"{slot}: a node")
                children.append(None)
                continue
            if isinstance(item, YSeq):
                self.report.error(item.pos, f"'{slot}' of {owner} takes one node, not a list", key=slot,
                                  expected="one node; wrap several in a sequence")
                children.append(None)
                continue
            child = self.node(item, scope, stack)
            if slot == "condition" and child is not None and child.category == "skill" \
                    and SKILLS[child.kind].category == "action":
                guards = [s.name for s in SKILLS.values() if s.category != "action"]
                self.report.error(Pos(child.file, child.line, child.column),
                                  f"the condition of {owner} must be a condition, but {child.kind} is an action",
                                  key="condition", expected=", ".join(guards))
                child = None
            children.append(child)
        if values is not None and kind.check is not None and not contains_unbound(values):
            problems = kind.check(values)
            for problem in problems:
                self.report.error(pos, problem, key=owner, expected=", ".join(p.name for p in kind.params))
            if problems:
                values = None
        if values is None or any(child is None for child in children):
            return None
        return NodeSpec(owner, "decorator", name, values, tuple(c for c in children if c is not None),
                        pos.file, pos.line, pos.column)

    def subtree_call(self, subtree: Subtree, body: YValue | None, pos: Pos, scope: Scope,
                     stack: tuple[str, ...]) -> NodeSpec | None:
        if subtree.name in stack:
            chain = " -> ".join([*stack[stack.index(subtree.name):], subtree.name])
            self.report.error(pos, f"recursive subtree: {chain}", key=subtree.name,
                              expected="a subtree may not call itself, directly or through others")
            return None
        if body is not None and not isinstance(body, YMap):
            if isinstance(body, YScalar) and body.value is None:
                body = None
            else:
                self.report.error(body.pos, f"the arguments of subtree {subtree.name} must be a mapping",
                                  expected=listing(subtree.params) or "no arguments ({})")
                return None
        name = self.display_name(body, subtree.name)
        specs = [binding.param for binding in subtree.params.values() if binding.param is not None]
        args = self.params(f"subtree {subtree.name}", specs, body, pos, scope)
        if args is None or subtree.tree is None:
            return None
        inner = dict(self.parameters)
        for key, binding in subtree.params.items():
            value = args.get(key, binding.value)
            inner[key] = Binding(binding.param, value, pos)
        first_new = self.report.mark()
        self.budget.enter_call(subtree.name, pos)
        try:
            root = self.node(subtree.tree, inner, (*stack, subtree.name))
        finally:  # also when too many errors stop the load: the ones so far still say which call
            self.budget.leave_call()
            self.report.amend(first_new, lambda error: _called_from(error, subtree.name, pos))
        if root is None:
            return None
        return NodeSpec(subtree.name, "subtree", name, args, (root,), pos.file, pos.line, pos.column)


def _called_from(error: MissionError, subtree: str, call: Pos) -> MissionError:
    """The error, noting the call whose arguments led to it (errors inside a subtree body)."""
    if (error.line, error.column) == (call.line, call.column) or "(in subtree " in error.message \
            or error.message.startswith("recursive subtree"):
        return error
    return MissionError(error.file, error.line, error.column,
                        f"{error.message} (in subtree {subtree} called at line {call.line})",
                        key=error.key, expected=error.expected, suggestion=error.suggestion)
