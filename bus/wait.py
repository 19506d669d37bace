"""Event-based waits on the bus: no sleeps as synchronisation."""

from __future__ import annotations

import collections
import threading
from collections.abc import Iterable

import zenoh

from bus.node import LIVELINESS_PREFIX, Bus, Publisher


def wait_for_match(publisher: Publisher, timeout_s: float = 10.0) -> bool:
    """Block until some subscriber matches ``publisher`` (so the first message is not lost)."""
    matched = threading.Event()
    listener = publisher._pub.declare_matching_listener(
        lambda status: matched.set() if status.matching else None
    )
    try:
        if publisher.matching():
            return True
        return matched.wait(timeout_s)
    finally:
        listener.undeclare()


def wait_for_node(bus: Bus, node_name: str, timeout_s: float = 10.0) -> bool:
    """Block until a node's liveliness token is visible (the node is up)."""
    alive = threading.Event()
    key = bus.key(f"{LIVELINESS_PREFIX}/{node_name}")

    def on_sample(sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            alive.set()

    sub = bus.session.liveliness().declare_subscriber(key, on_sample, history=True)
    try:
        return alive.wait(timeout_s)
    finally:
        sub.undeclare()


def watch_node(bus: Bus, node_name: str, on_gone) -> object:
    """Call ``on_gone()`` when a node's liveliness token disappears (process died or hung)."""
    key = bus.key(f"{LIVELINESS_PREFIX}/{node_name}")

    def on_sample(sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.DELETE:
            on_gone()

    return bus.session.liveliness().declare_subscriber(key, on_sample, history=True)


class Liveliness:
    """Which nodes' liveliness tokens are visible now; waits are on events, never sleeps."""

    def __init__(self, bus: Bus) -> None:
        self._cond = threading.Condition()
        self.alive: dict[str, bool] = {}
        self.changes: collections.Counter[str] = collections.Counter()
        key = bus.key(f"{LIVELINESS_PREFIX}/*")
        self._sub = bus.session.liveliness().declare_subscriber(key, self._on_sample, history=True)

    def _on_sample(self, sample: zenoh.Sample) -> None:
        name = str(sample.key_expr).rsplit("/", 1)[-1]
        with self._cond:
            self.alive[name] = sample.kind == zenoh.SampleKind.PUT
            self.changes[name] += 1
            self._cond.notify_all()

    def wait(self, names: str | Iterable[str], alive: bool = True, timeout_s: float = 30.0) -> bool:
        """Block until every named node is alive (or, ``alive=False``, gone); False on timeout."""
        wanted = [names] if isinstance(names, str) else list(names)
        with self._cond:
            return self._cond.wait_for(lambda: all(self.alive.get(n, False) == alive for n in wanted), timeout_s)

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except Exception:  # noqa: BLE001 - the session may be gone
            pass


def wait_for_subscriber(bus: Bus, probe_topic: str, timeout_s: float = 30.0) -> bool:
    """Block until some session subscribes a key only the recorder's `sk8o/<robot>/**` matches."""
    pub = bus.session.declare_publisher(bus.key(probe_topic))
    matched = threading.Event()
    listener = pub.declare_matching_listener(lambda s: matched.set() if s.matching else None)
    try:
        # zenoh's stub says bool; at runtime this is a MatchingStatus with a .matching field
        return pub.matching_status.matching or matched.wait(timeout_s)  # type: ignore[attr-defined]
    finally:
        listener.undeclare()
        pub.undeclare()
