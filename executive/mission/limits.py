"""Bounds on what loading one mission may cost (the bounded read itself is common.boundedfile).

A mission is a hand-written file of a few kilobytes and at most a few hundred nodes. Every bound here is
far above that and far below what hurts: loading stays within a couple of seconds and well under 200 MB
whatever a file holds, and a file past a bound gets one positioned error instead of being built.
Pure-Python YAML reads about 60 kB/s on a slow machine, which is what sets the byte and value bounds.
"""

from __future__ import annotations

from common.boundedfile import FileTooBig, NotARegularFile, kib, read_bounded

__all__ = [
    "MAX_FILE_BYTES", "MAX_DEPTH", "MAX_VALUES", "MAX_SCALAR_CHARS", "MAX_TREE_NODES", "MAX_TREE_DEPTH",
    "MAX_CHECKED_NODES",
    "MAX_TREE_VALUES", "MAX_ERRORS", "FileTooBig", "NotARegularFile", "read_bounded", "kib",
]

MAX_FILE_BYTES = 256 * 1024
"""A mission file's size, checked before it is read (the shipped missions are about 4 kB)."""
MAX_DEPTH = 200
"""Nesting of YAML lists and mappings."""
MAX_VALUES = 10_000
"""YAML values (scalars, lists, mappings) in the file, counting each alias as the whole value it repeats."""
MAX_SCALAR_CHARS = 10_000
"""Length of one scalar or key."""
MAX_TREE_NODES = 10_000
"""Nodes of the tree after subtree expansion (and of each subtree's own expansion)."""
MAX_TREE_DEPTH = 100
"""Nodes from the root down to any node after expansion: a chain of subtrees must not exhaust Python's stack."""
MAX_CHECKED_NODES = 5 * MAX_TREE_NODES
"""Nodes built in all while checking: each subtree is checked on its own and again at every call."""
MAX_TREE_VALUES = 50_000
"""Items of list and point parameter values over all nodes built (a list parameter is copied per use)."""
MAX_ERRORS = 100
"""Errors reported for one file; past it, one more error says the rest were not looked for."""
