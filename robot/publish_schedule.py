"""When a node that checks its inputs at ``check_hz`` sends its output at ``rate_hz`` (arbiter, bridge).

A fresh input goes out at once and restarts the period (a camera frame reaches the motors after the
hops, not after a timer's phase). Otherwise the output is due at the period's deadline, where a
check within half a check period counts as on time, so timer jitter does not stretch a 66.7 ms
period to the next check (83.3 ms); a deadline missed by more than a period restarts from now
instead of sending a burst of catch-up messages.
"""

from __future__ import annotations

from common.clock import nanoseconds


class PublishSchedule:
    def __init__(self, rate_hz: float, check_hz: float) -> None:
        self.period_ns = nanoseconds(1.0 / rate_hz)
        self.slack_ns = nanoseconds(0.5 / check_hz)
        self.next_ns: int | None = None

    def due(self, now_ns: int, fresh: bool) -> bool:
        """Whether the output goes out at this check (it also goes out when its meaning changed)."""
        return fresh or self.next_ns is None or now_ns >= self.next_ns - self.slack_ns

    def sent(self, now_ns: int, fresh: bool, on_time: bool) -> None:
        """Record a send: ``on_time`` is what :meth:`due` said (a send off schedule keeps the deadline)."""
        if fresh:
            self.next_ns = now_ns + self.period_ns
        elif on_time:
            next_ns = self.next_ns
            late = next_ns is None or now_ns - next_ns > self.period_ns
            self.next_ns = (now_ns if late or next_ns is None else next_ns) + self.period_ns


__all__ = ["PublishSchedule"]
