"""Mission errors that point at a place in a file and say what would be right there."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["MissionError", "MissionErrors", "nearest", "listing", "clip"]

_MAX_NAME = 100
"""Longer words are not misspelt names; comparing them costs time quadratic in their length."""
_MAX_CANDIDATES = 100
"""Names compared per suggestion: a file with thousands of names must not make each error cost seconds."""
_MAX_LISTED = 20
"""Names listed in an `expected:` line before it says how many there are in all."""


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


def clip(text: str, limit: int = 60) -> str:
    """A name or value short enough to quote in a one-line message."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def listing(names: Iterable[str], prefix: str = "") -> str:
    """Names for an `expected:` line, comma-separated; past _MAX_LISTED it ends with how many in all."""
    shown: list[str] = []
    count = 0
    for name in names:
        count += 1
        if count <= _MAX_LISTED:
            shown.append(prefix + name)
    more = f", ... ({count} in all)" if count > _MAX_LISTED else ""
    return ", ".join(shown) + more


class MissionError(Exception):
    """One problem in a mission file: where it is, which key, what was expected, a suggestion.

    str() is the whole message, compiler style: `file:line:col: error: message`, then an indented
    `expected:` line and a `did you mean X?` line when known. line and column count from 1.
    """

    def __init__(
        self,
        file: str,
        line: int,
        column: int,
        message: str,
        key: str | None = None,
        expected: str | None = None,
        suggestion: str | None = None,
    ) -> None:
        self.file = file
        self.line = line
        self.column = column
        self.message = message
        self.key = key
        self.expected = expected
        self.suggestion = suggestion
        super().__init__(str(self))

    def __str__(self) -> str:
        text = f"{self.file}:{self.line}:{self.column}: error: {self.message}"
        if self.expected:
            text += f"\n    expected: {self.expected}"
        if self.suggestion:
            text += f"\n    did you mean {self.suggestion}?"
        return text

    def sort_key(self) -> tuple[str, int, int, str]:
        return (self.file, self.line, self.column, self.message)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MissionError) and str(self) == str(other)

    def __hash__(self) -> int:
        return hash(str(self))


class MissionErrors(Exception):
    """All the errors found in one mission file, in file order; raised by `load_mission`."""

    def __init__(self, errors: Iterable[MissionError]) -> None:
        self.errors: list[MissionError] = sorted(set(errors), key=MissionError.sort_key)
        super().__init__(str(self))

    def __str__(self) -> str:
        count = len(self.errors)
        lines = [str(error) for error in self.errors]
        lines.append(f"{count} error{'s' if count != 1 else ''}")
        return "\n".join(lines)
