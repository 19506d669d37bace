"""Reading a small input file (a mission, a world) without trusting what the path points at.

A path given on the command line may name a fifo that never ends, a device such as /dev/zero, or a
file swapped after it was checked. The read never blocks and never reads more than its limit + 1
bytes, so a caller can report "too big" instead of running out of memory.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

__all__ = ["FileTooBig", "NotARegularFile", "kib", "read_bounded"]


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
