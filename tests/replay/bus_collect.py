"""Collecting everything a replay puts on a test bus, in arrival order."""

from __future__ import annotations

import threading

from bus.envelope import Envelope
from bus_schemas.registry import split_key


class Collected:
    """Every sample on sk8o/<robot>/** in arrival order: (topic, seq, stamp_ns, payload)."""

    def __init__(self, bus) -> None:
        self.items: list[tuple[str, int, int, bytes]] = []
        self.cond = threading.Condition()
        self.sub = bus.session.declare_subscriber(f"sk8o/{bus.robot}/**", self.on_sample)

    def on_sample(self, sample) -> None:
        _, name = split_key(str(sample.key_expr))
        env = Envelope.decode(sample.attachment.to_bytes())
        with self.cond:
            self.items.append((name, env.seq, env.stamp_ns, sample.payload.to_bytes()))
            self.cond.notify_all()

    def without_clock(self):
        with self.cond:
            return [i for i in self.items if i[0] != "clock"]

    def wait_for(self, count: int, timeout_s: float = 10.0) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: sum(i[0] != "clock" for i in self.items) >= count, timeout_s)
