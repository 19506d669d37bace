"""The time base of what is on the bus, for the nodes that only watch it (recorder, viewer).

A simulation or a replay stamps its messages on its own clock and says so on `clock`; a recorder
that logged them at its wall clock would put two time bases in one file (log times in 2026, header
stamps a few seconds after zero). Following `clock` keeps them one: while `clock` ticks, "now" is
the last tick's time, carried forward by the wall clock at the tick's rate for at most
``MAX_CARRY_S`` (a tick that stops coming must not let time run on), never going backwards. Without
`clock` it is the node's own clock, as on the robot.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import Clock

CLOCK_TOPIC = "clock"
MAX_CARRY_S = 0.2  # a few of the simulator's 15 Hz steps
JUMP_BACK_NS = 1_000_000_000  # a tick this far behind is a loop or a seek, not jitter


class BusTime:
    """``now_ns()``: the bus's simulated or replayed time while `clock` ticks, else ``fallback``'s."""

    def __init__(self, fallback: Clock, monotonic_ns: Callable[[], int] = time.monotonic_ns) -> None:
        self.fallback = fallback
        self._monotonic_ns = monotonic_ns
        self._lock = threading.Lock()
        self._tick: tuple[int, float, int] | None = None  # bus time, rate, monotonic ns at receipt
        self._last_ns = 0

    @property
    def following(self) -> bool:
        """Whether a `clock` tick has been seen (the bus runs on simulated or replayed time)."""
        return self._tick is not None

    def observe(self, topic: str, payload: bytes) -> None:
        """Offer every message; `clock` ticks set the time base, anything else is ignored."""
        if topic != CLOCK_TOPIC:
            return
        tick = m.ClockTick()
        try:
            tick.ParseFromString(payload)
        except Exception:  # noqa: BLE001 - a garbled tick leaves the time base as it was
            return
        bus_ns = tick.now.ToNanoseconds()
        with self._lock:
            if bus_ns < self._last_ns - JUMP_BACK_NS:
                self._last_ns = 0  # a replay looped or seeks back: time restarts there
            self._tick = (bus_ns, 0.0 if tick.paused else max(tick.rate, 0.0), self._monotonic_ns())

    def now_ns(self) -> int:
        with self._lock:
            if self._tick is None:
                return self.fallback.now_ns()
            bus_ns, rate, at_ns = self._tick
            carried = min(self._monotonic_ns() - at_ns, int(MAX_CARRY_S * 1e9)) * rate
            self._last_ns = max(self._last_ns, bus_ns + int(carried))
            return self._last_ns


__all__ = ["BusTime", "CLOCK_TOPIC", "MAX_CARRY_S"]
