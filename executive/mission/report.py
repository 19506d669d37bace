"""The errors found while checking one mission: collected in order, at most MAX_ERRORS places.

A place is (file, line, column, key). The same place reported again (a subtree body checked on its own and
again at every call) costs nothing towards the limit, and `unique` keeps the first report of each.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from executive.mission.errors import MissionError, clip, listing, nearest
from executive.mission.limits import MAX_ERRORS
from executive.mission.yamlsource import Pos

__all__ = ["Report", "TooManyErrors", "unique"]

Place = tuple[str, int, int, str | None]


class TooManyErrors(Exception):
    """MAX_ERRORS different errors are recorded; `pos` is where the next one was found."""

    def __init__(self, pos: Pos) -> None:
        super().__init__(f"too many errors at {pos}")
        self.pos = pos


class Report:
    """Where the checks of one mission put their errors; raises TooManyErrors at a new place past the limit."""

    def __init__(self) -> None:
        self.errors: list[MissionError] = []
        self.places: set[Place] = set()  # where errors are, as unique sees them

    def adopt(self, errors: Sequence[MissionError]) -> None:
        """Errors found before checking (reading the YAML) count towards MAX_ERRORS too."""
        self.errors.extend(errors)
        self.places.update((e.file, e.line, e.column, e.key) for e in errors)

    def error(self, pos: Pos, message: str, *, key: str | None = None, expected: str | None = None,
              suggestion: str | None = None) -> None:
        place = (pos.file, pos.line, pos.column, key)
        if place not in self.places and len(self.places) >= MAX_ERRORS:
            raise TooManyErrors(pos)
        self.places.add(place)
        self.errors.append(MissionError(pos.file, pos.line, pos.column, message, key=key,
                                        expected=expected, suggestion=suggestion))

    def unknown_key(self, key: str, pos: Pos, where: str, valid: Sequence[str]) -> None:
        self.error(pos, f"unknown key '{clip(key)}' in {where}", key=key,
                   expected=listing(valid) if valid else "no keys", suggestion=nearest(key, valid))

    def mark(self) -> int:
        """How many errors there are so far; `amend(mark, ...)` rewrites the ones after it."""
        return len(self.errors)

    def amend(self, since: int, change: Callable[[MissionError], MissionError]) -> None:
        """Replace every error reported after `since` (a `mark()`) by `change(error)`; its place stays."""
        for index in range(since, len(self.errors)):
            self.errors[index] = change(self.errors[index])


def unique(errors: Sequence[MissionError]) -> list[MissionError]:
    """One error per place and key, the first reported: a subtree body checked on its own and again for
    each call would otherwise say the same thing several times."""
    seen: set[Place] = set()
    result = []
    for error in errors:
        place = (error.file, error.line, error.column, error.key)
        if place not in seen:
            seen.add(place)
            result.append(error)
    return result
