"""Walk a tree snapshot's nodes parent-first, children in tick order (one walk for every printer)."""

from __future__ import annotations

from typing import Callable, Iterable, Iterator, TypeVar

from bus_schemas import sk8o_msgs_pb2 as m

N = TypeVar("N")


def walk_tree(nodes: Iterable[N], node_id: Callable[[N], int],
              parent_id: Callable[[N], int]) -> Iterator[tuple[N, int]]:
    """(node, depth) in pre-order; roots are the nodes whose parent id is 0."""
    children: dict[int, list[N]] = {}
    for n in nodes:
        children.setdefault(parent_id(n), []).append(n)
    stack = [(n, 0) for n in reversed(children.get(0, []))]
    while stack:
        n, depth = stack.pop()
        yield n, depth
        stack.extend((c, depth + 1) for c in reversed(children.get(node_id(n), [])))


def walk_snapshot(snap: m.TreeSnapshot) -> Iterator[tuple[m.TreeNode, int]]:
    """Pre-order walk of a TreeSnapshot message's nodes."""
    return walk_tree(snap.nodes, lambda n: n.id, lambda n: n.parent_id)
