"""Event-based waits on the bus: no sleeps as synchronisation."""

from __future__ import annotations

import threading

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
