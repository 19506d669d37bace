"""Clocks: every node reads time here, never from time.time() directly.

`WallClock` is live time. `SimClock` is advanced by the simulator (or a test) and wakes anyone waiting
on it, so timers run on simulated time and tests need no sleeps. `ReplayClock` is a SimClock that
follows the `clock` topic of a replay.
"""

from __future__ import annotations

import threading
import time
from abc import ABC, abstractmethod

NS_PER_S = 1_000_000_000

# A message or a data timestamp further ahead of the receiver's clock than this is invalid, not
# fresh: clock skew between machines (or a faulty sender) must never make old data look new.
# Freshness itself is judged on the receiver's clock at receipt (docs/architecture.md, Time).
FUTURE_STAMP_TOLERANCE_S = 0.5


def seconds(ns: int) -> float:
    return ns / NS_PER_S


def nanoseconds(s: float) -> int:
    return int(round(s * NS_PER_S))


class Clock(ABC):
    @abstractmethod
    def now_ns(self) -> int: ...

    def now_s(self) -> float:
        return seconds(self.now_ns())

    @abstractmethod
    def wait_until(self, deadline_ns: int, stop: threading.Event, max_wait_s: float = 0.5) -> bool:
        """Block until the clock reaches ``deadline_ns`` or ``stop`` is set.

        Returns True when the deadline was reached. ``max_wait_s`` bounds one real wait so a stop
        request is always noticed quickly.
        """


    def wake(self) -> None:  # noqa: B027 - optional hook, intentionally a no-op by default (live time)
        """Wake every waiter so it can notice a stop request (no-op for live time)."""


class WallClock(Clock):
    def now_ns(self) -> int:
        return time.time_ns()

    def wait_until(self, deadline_ns: int, stop: threading.Event, max_wait_s: float = 0.5) -> bool:
        while not stop.is_set():
            remaining = seconds(deadline_ns - self.now_ns())
            if remaining <= 0:
                return True
            stop.wait(min(remaining, max_wait_s))
        return False


class SimClock(Clock):
    """Time that moves only when told to; waiters wake on every change."""

    def __init__(self, start_ns: int = 0) -> None:
        self._now_ns = int(start_ns)
        self._cond = threading.Condition()

    def now_ns(self) -> int:
        with self._cond:
            return self._now_ns

    def set_ns(self, now_ns: int) -> None:
        with self._cond:
            if now_ns < self._now_ns:
                raise ValueError(f"simulated time cannot go back ({now_ns} < {self._now_ns} ns)")
            self._now_ns = int(now_ns)
            self._cond.notify_all()

    def advance_s(self, dt_s: float) -> int:
        with self._cond:
            self._now_ns += nanoseconds(dt_s)
            self._cond.notify_all()
            return self._now_ns

    def wake(self) -> None:
        with self._cond:
            self._cond.notify_all()

    def wait_until(self, deadline_ns: int, stop: threading.Event, max_wait_s: float = 0.5) -> bool:
        with self._cond:
            while self._now_ns < deadline_ns:
                if stop.is_set():
                    return False
                self._cond.wait(max_wait_s)
            return True


class ReplayClock(SimClock):
    """Follows recorded time; may jump back when a replay loops or seeks."""

    def set_ns(self, now_ns: int) -> None:
        with self._cond:
            self._now_ns = int(now_ns)
            self._cond.notify_all()


class OffsetWallClock(WallClock):
    """Live time shifted by a fixed offset: a node whose clock runs ``offset_s`` off the machine's.

    Fault injection and multi-machine tests (`sk8o node NAME --clock-offset S`): the node stamps,
    times and judges freshness on this clock, exactly as a node on a machine with a skewed clock.
    It is still live time, so the node judges stamps like any WallClock node.
    """

    def __init__(self, offset_s: float = 0.0) -> None:
        import math

        if not math.isfinite(offset_s):
            raise ValueError(f"clock offset must be finite, got {offset_s}")
        self.offset_s = float(offset_s)
        self.offset_ns = nanoseconds(offset_s)

    def now_ns(self) -> int:
        return time.time_ns() + self.offset_ns
