"""Mission errors that point at a place in a file and say what would be right there.

`nearest`, the "did you mean" suggestion, is common.yamlpos's (shared with worlds and the robot config).
"""

from __future__ import annotations

from collections.abc import Iterable

from common.yamlpos import nearest

__all__ = ["MissionError", "MissionErrors", "nearest", "listing", "clip"]

_MAX_LISTED = 20
"""Names listed in an `expected:` line before it says how many there are in all."""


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
