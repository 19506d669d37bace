"""Where a YAML error is, and which valid name was meant: shared by missions, worlds and the robot config.

Positions count from 1 (line and column), as editors and compilers print them; ruamel counts from 0.
`node_position` finds a key or item of a round-trip document (CommentedMap / CommentedSeq),
`mark_position` a ruamel mark (a composed node's start, a syntax error), `byte_position` an offset in
the file's bytes (a byte that is not UTF-8). `nearest` is the "did you mean" suggestion, `did_you_mean`
the same as the inline hint worlds and the robot config append to a message.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from typing import Any

from ruamel.yaml.comments import CommentedMap, CommentedSeq

__all__ = ["node_position", "mark_position", "problem_position", "byte_position", "nearest", "did_you_mean"]

_MAX_NAME = 100
"""Longer words are not misspelt names; comparing them costs time quadratic in their length."""
_MAX_CANDIDATES = 100
"""Names compared per suggestion: a file with thousands of names must not make each error cost seconds."""


def node_position(node: Any, key: Any = None, default: tuple[int, int] = (1, 1)) -> tuple[int, int]:
    """(line, column) of key `key` of a mapping, of item `key` of a sequence, else of `node` itself.

    `default` when ruamel knows no position (no node, a key merged in with <<, a plain value).
    """
    try:
        if isinstance(node, CommentedMap) and key in node:
            line, column = node.lc.key(key)
            return line + 1, column + 1
        if isinstance(node, CommentedSeq) and isinstance(key, int) and key < len(node):
            line, column = node.lc.item(key)
            return line + 1, column + 1
        if hasattr(node, "lc"):
            return node.lc.line + 1, node.lc.col + 1
    except (AttributeError, KeyError, TypeError):
        pass
    return default


def mark_position(mark: Any, default: tuple[int, int] = (1, 1)) -> tuple[int, int]:
    """(line, column) of a ruamel mark (`node.start_mark`, an error's mark); `default` for None."""
    if mark is None:
        return default
    return mark.line + 1, mark.column + 1


def problem_position(exc: Any, default: tuple[int, int] = (1, 1)) -> tuple[int, int]:
    """(line, column) of a ruamel MarkedYAMLError: its problem, else its context; `default` for neither."""
    return mark_position(exc.problem_mark or exc.context_mark, default)


def byte_position(data: bytes, offset: int) -> tuple[int, int]:
    """(line, column) of byte `offset` of a file's bytes; the column counts bytes."""
    line = data.count(b"\n", 0, offset) + 1
    column = offset - (data.rfind(b"\n", 0, offset) + 1) + 1
    return line, column


def nearest(word: str, candidates: Iterable[str]) -> str | None:
    """The closest valid name to a typo (difflib ratio >= 0.6), for "did you mean ...?".

    Of many candidates only the _MAX_CANDIDATES closest in length are compared.
    """
    if len(word) > _MAX_NAME:
        return None
    names = sorted({name for name in candidates if len(name) <= _MAX_NAME})
    if len(names) > _MAX_CANDIDATES:
        names = sorted(names, key=lambda name: abs(len(name) - len(word)))[:_MAX_CANDIDATES]
    matches = difflib.get_close_matches(word, names, n=1, cutoff=0.6)
    return matches[0] if matches else None


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """"; did you mean 'X'?" to end a one-line message, for the nearest candidate X ("" when none is near)."""
    near = nearest(word, candidates)
    return f"; did you mean '{near}'?" if near else ""
