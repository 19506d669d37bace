"""The live table of `sk8o test`: a row per finished run, and a footer saying what is running.

On a terminal the footer is redrawn in place; into a file or a CI log each row is one plain line and
the footer is left out, so the log reads top to bottom.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from scenarios.results import ERROR, FAILED, PASSED, RunResult

_MARK = {PASSED: "PASS", FAILED: "FAIL", ERROR: "ERROR"}
HEADER = f"{'':5} {'run':<44} {'result':<10} {'sim s':>6} {'wall s':>7} {'clear m':>7}  first failure"


class LiveTable:
    def __init__(self, total: int, stream: TextIO | None = None) -> None:
        self.total = total
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.done: list[RunResult] = []
        self.running: set[str] = set()
        self.start = time.perf_counter()
        self._footer = False
        self._write(HEADER)

    def started(self, run_id: str) -> None:
        self.running.add(run_id)
        self._redraw()

    def finished(self, result: RunResult) -> None:
        self.running.discard(result.run_id)
        self.done.append(result)
        s = result.summary
        first = result.failures[0] if result.failures else ""
        row = (f"{_MARK.get(result.outcome, '?'):<5} {result.run_id[:44]:<44} {str(s.get('result', '-')):<10} "
               f"{_fmt(s.get('sim_time_s'), 6, 1)} {result.wall_s:7.1f} {_fmt(s.get('min_clearance_m'), 7, 3)}  "
               f"{first[:100]}")
        self._write(row)

    def close(self) -> str:
        """Clear the footer and return the totals line."""
        self._clear()
        passed = sum(r.outcome == PASSED for r in self.done)
        failed = sum(r.outcome == FAILED for r in self.done)
        errors = sum(r.outcome == ERROR for r in self.done)
        return (f"{len(self.done)} run(s): {passed} passed, {failed} failed, {errors} error(s) "
                f"in {time.perf_counter() - self.start:.0f} s")

    def _write(self, line: str) -> None:
        self._clear()
        print(line, file=self.stream, flush=True)
        self._redraw()

    def _clear(self) -> None:
        if self.tty and self._footer:
            self.stream.write("\r\033[K")
            self._footer = False

    def _redraw(self) -> None:
        if not self.tty:
            return
        self._clear()
        running = ", ".join(sorted(self.running))
        self.stream.write(f"[{len(self.done)}/{self.total} done, {time.perf_counter() - self.start:.0f} s] "
                          f"running: {running[:120] or '-'}")
        self.stream.flush()
        self._footer = True


def _fmt(value: object, width: int, digits: int) -> str:
    return f"{value:{width}.{digits}f}" if isinstance(value, (int, float)) else f"{'-':>{width}}"
