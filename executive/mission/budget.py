"""The bounds of executive.mission.limits on what expanding a mission's tree may build, counted as it is built.

Subtree calls multiply: two calls per level make a million nodes in 20 levels. So nodes and list values are
counted as they are built, and the first one past a bound stops the load with a single error (`Refused`)
at the call (or value) that crossed it; nothing past the bound is built.
"""

from __future__ import annotations

from executive.mission.errors import MissionError
from executive.mission.limits import MAX_CHECKED_NODES, MAX_TREE_DEPTH, MAX_TREE_NODES, MAX_TREE_VALUES
from executive.mission.yamlsource import Pos

__all__ = ["Budget", "Refused"]


class Refused(Exception):
    """A bound of the expanded tree was crossed: the load stops with this one error."""

    def __init__(self, error: MissionError) -> None:
        super().__init__(str(error))
        self.error = error


class Budget:
    """Nodes, depth and parameter values built so far, and the subtree calls being expanded."""

    def __init__(self) -> None:
        self.expanding = "the tree"  # what is being built: the tree, or a subtree checked on its own
        self.calls: list[tuple[str, Pos]] = []  # the subtree calls being expanded, innermost last
        self.built = 0  # nodes of the current expansion
        self.depth = 0  # nodes from the root of the current expansion down to the one being built
        self.built_total = 0  # nodes built in all
        self.values_total = 0  # list and mapping items in parameter values, in all

    def start_expansion(self, what: str) -> None:
        self.expanding = what
        self.built = 0

    def enter(self, pos: Pos) -> None:
        """One node deeper, and one more node built; `leave` when it is built."""
        self.depth += 1
        self.count_node(pos)

    def leave(self) -> None:
        self.depth -= 1

    def enter_call(self, subtree: str, pos: Pos) -> None:
        """The body of a call of `subtree` at `pos` is being expanded (until `leave_call`)."""
        self.calls.append((subtree, pos))

    def leave_call(self) -> None:
        self.calls.pop()

    def count_node(self, pos: Pos) -> None:
        """One more node built; past MAX_TREE_NODES (or MAX_CHECKED_NODES in all) the load stops here."""
        self.built += 1
        self.built_total += 1
        if self.built <= MAX_TREE_NODES and self.built_total <= MAX_CHECKED_NODES \
                and self.depth <= MAX_TREE_DEPTH:
            return
        at = f" at this call of subtree '{self.calls[-1][0]}'" if self.calls else ""
        where = self.calls[-1][1] if self.calls else pos
        if self.depth > MAX_TREE_DEPTH:  # a chain of subtrees; deeper would reach Python's recursion limit
            message = f"{self.expanding} nests more than {MAX_TREE_DEPTH} nodes deep{at}"
        elif self.built > MAX_TREE_NODES:
            message = (f"{self.expanding} expands to more than {MAX_TREE_NODES} nodes{at}"
                       + (" (every call copies the subtree's whole tree)" if at else ""))
        else:
            message = (f"checking the subtrees builds more than {MAX_CHECKED_NODES} nodes in all{at} "
                       "(each subtree is checked on its own and again at every call)")
        raise Refused(MissionError(where.file, where.line, where.column, message))

    def count_values(self, count: int, pos: Pos, what: str) -> None:
        """More list or mapping items copied into parameter values; past MAX_TREE_VALUES the load stops."""
        self.values_total += count
        if self.values_total > MAX_TREE_VALUES:
            raise Refused(MissionError(pos.file, pos.line, pos.column,
                                       f"the tree's parameters hold more than {MAX_TREE_VALUES} list and point "
                                       f"values at {what} (every use copies the whole value)"))
