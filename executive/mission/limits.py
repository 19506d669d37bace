"""Bounds on what loading one mission may cost, and the bounded read of a mission file.

A mission is a hand-written file of a few kilobytes and at most a few hundred nodes. Every bound here is
far above that and far below what hurts: loading stays within a couple of seconds and well under 200 MB
whatever a file holds, and a file past a bound gets one positioned error instead of being built.
Pure-Python YAML reads about 60 kB/s on a slow machine, which is what sets the byte and value bounds.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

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


class NotARegularFile(OSError):
    """A path that is a directory, device, fifo or socket: reading it could block or never end."""


class FileTooBig(OSError):
    """A file over its size limit; `size` is its size in bytes (from stat, or at least limit + 1)."""

    def __init__(self, size: int, limit: int) -> None:
        self.size = size
        self.limit = limit
        super().__init__(f"larger than {kib(limit)} ({size} bytes)")


def kib(size: int) -> str:
    """A byte limit as people write it: 262144 -> '256 KiB'."""
    return f"{size // 1024} KiB" if size % 1024 == 0 else f"{size} bytes"


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a fifo"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a plain file"


def read_bounded(path: str | Path, limit: int) -> bytes:
    """The bytes of a regular file of at most `limit` bytes; never blocks on a fifo, never reads past limit.

    Raises NotARegularFile, FileTooBig or another OSError (missing, unreadable).
    """
    before = os.stat(path)
    if not stat.S_ISREG(before.st_mode):
        raise NotARegularFile(f"not a regular file ({_kind(before.st_mode)})")
    if before.st_size > limit:
        raise FileTooBig(before.st_size, limit)
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # a fifo swapped in after stat: no block
    with os.fdopen(descriptor, "rb") as handle:
        opened = os.fstat(handle.fileno())
        if not stat.S_ISREG(opened.st_mode):
            raise NotARegularFile(f"not a regular file ({_kind(opened.st_mode)})")
        data = handle.read(limit + 1)
    if len(data) > limit:
        raise FileTooBig(max(len(data), opened.st_size), limit)
    return data
