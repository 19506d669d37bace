"""Checks of the files commands are given, done before anything opens (a bus, a window, a writer)."""

from __future__ import annotations

from pathlib import Path

MCAP_MAGIC = b"\x89MCAP0\r\n"


def recording_problem(path: Path) -> str | None:
    """What is wrong with ``path`` as an MCAP recording, one line, or None when it starts like one.

    The readers skip what they cannot parse, so a text file would otherwise read as an empty
    recording ("0 messages"), and a directory ends in an IsADirectoryError traceback.
    """
    if not path.exists():
        return f"{path}: no such recording"
    if not path.is_file():
        return f"{path}: not a file (a recording is one .mcap file)"
    try:
        with open(path, "rb") as f:
            head = f.read(len(MCAP_MAGIC))
    except OSError as exc:
        return f"{path}: cannot read: {exc.strerror or exc}"
    if head != MCAP_MAGIC:
        return f"{path}: not an MCAP recording (no MCAP magic at the start)"
    return None
