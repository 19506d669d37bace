"""Typed publish/subscribe over Zenoh, and the node base every process builds on.

A `Bus` owns one Zenoh session (several nodes in one process share it). A `Node` owns a clock, its
publishers and subscribers and a liveliness token. Decoding goes through the topic registry; a bad
payload or an exception in a callback is caught, logged once per topic, counted in `node.stats()` and
dropped: it never kills the node, and good messages keep flowing.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Callable, Generic, TypeVar

import zenoh
from google.protobuf.message import DecodeError, Message

from bus.clock import Clock, WallClock, nanoseconds
from bus.config import BusConfig
from bus.envelope import BadEnvelopeError, Envelope
from bus.envelope import pack as pack_envelope
from bus_schemas.registry import Rate, Topic, key_expr, split_key, topic as lookup_topic

log = logging.getLogger("sk8o.bus")

M = TypeVar("M", bound=Message)

LIVELINESS_PREFIX = "@alive"


@dataclass(slots=True)
class Received(Generic[M]):
    """A decoded message with its envelope."""

    topic: str
    msg: M
    stamp_ns: int
    seq: int
    sender: str


@dataclass
class TopicStats:
    published: int = 0
    received: int = 0
    malformed: int = 0
    callback_errors: int = 0
    last_error: str = ""


class BusOpenError(RuntimeError):
    """The Zenoh session cannot be opened (no router at the endpoint, port taken, bad config)."""


class Bus:
    """One Zenoh session plus the robot name that prefixes every key."""

    def __init__(self, config: BusConfig | None = None) -> None:
        self.config = config or BusConfig()
        self.robot = self.config.robot
        try:
            self.session = zenoh.open(self.config.to_zenoh())
        except zenoh.ZError as exc:
            c = self.config
            where = ", ".join(f"{k} {', '.join(v)}" for k, v in (("connect", c.connect), ("listen", c.listen)) if v)
            hint = " Is the router running ('sk8o router')?" if c.mode == "client" or c.connect else ""
            raise BusOpenError(f"cannot open the Zenoh session (mode {c.mode}{', ' + where if where else ''}): "
                               f"{str(exc).split('  at ')[0].rstrip('!. ')}.{hint}") from None
        self._closed = False

    def key(self, name: str) -> str:
        return key_expr(name, self.robot)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.session.close()

    def __enter__(self) -> "Bus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def encoding_for(t: Topic) -> zenoh.Encoding:
    return zenoh.Encoding.APPLICATION_PROTOBUF.with_schema(t.type_name)


class Publisher(Generic[M]):
    """Stamps, sequences and sends one topic's messages."""

    def __init__(self, node: "Node", t: Topic, block: bool | None = None) -> None:
        """``block``: block instead of dropping when a reader falls behind (default: all but latest-value
        topics block; replay blocks on every topic so nothing is lost at 10x)."""
        self._node = node
        self.topic = t
        if block is None:
            block = t.rate is not Rate.LATEST
        congestion = zenoh.CongestionControl.BLOCK if block else zenoh.CongestionControl.DROP
        self._pub = node.bus.session.declare_publisher(
            node.bus.key(t.name), encoding=encoding_for(t), congestion_control=congestion
        )
        self._seq = 0
        self._lock = threading.Lock()
        self._sender = node.name.encode("utf-8")
        self._stats = node._stats[t.name]

    def publish(self, msg: M, stamp_ns: int | None = None) -> int:
        """Send ``msg``; returns its sequence number."""
        if not isinstance(msg, self.topic.message_type):
            raise TypeError(
                f"topic {self.topic.name} carries {self.topic.type_name}, not {type(msg).__name__}"
            )
        payload = msg.SerializeToString()
        return self.publish_bytes(payload, stamp_ns)

    def publish_bytes(self, payload: bytes, stamp_ns: int | None = None, seq: int | None = None) -> int:
        """Send an already serialized payload (replay keeps the recorded bytes unchanged)."""
        with self._lock:
            self._seq += 1
            seq = self._seq if seq is None else seq
        stamp = self._node.clock.now_ns() if stamp_ns is None else int(stamp_ns)
        if self._node.send_to_bus:
            self._pub.put(payload, attachment=pack_envelope(stamp, seq, self._sender))
        self._stats.published += 1
        for tap in self._node.taps:
            tap(self.topic.name, payload, stamp, seq)
        return seq

    def matching(self) -> bool:
        """True when at least one subscriber matches this publisher."""
        return bool(self._pub.matching_status.matching)

    def close(self) -> None:
        self._pub.undeclare()


class LatestReader(Generic[M]):
    """The newest message of a latest-value topic, through a ring of one (never stalls the session)."""

    def __init__(self, node: "Node", t: Topic) -> None:
        self._node = node
        self.topic = t
        self._sub = node.bus.session.declare_subscriber(node.bus.key(t.name), zenoh.handlers.RingChannel(1))
        self._last: Received[M] | None = None

    def get(self) -> Received[M] | None:
        """The newest good message so far (a malformed newer one is counted and skipped)."""
        sample = self._sub.try_recv()
        if sample is not None:
            received = self._node._decode(self.topic, sample)
            if received is not None:
                self._last = received
        return self._last

    def close(self) -> None:
        self._sub.undeclare()


class Node:
    """Base of every sk8o process: session, clock, pub/sub, liveliness, timers, clean shutdown."""

    def __init__(self, name: str, bus: Bus | None = None, clock: Clock | None = None) -> None:
        self.name = name
        self._owns_bus = bus is None
        self.bus = bus or Bus()
        self.clock = clock or WallClock()
        self._stats: dict[str, TopicStats] = defaultdict(TopicStats)
        self._logged_error: set[str] = set()
        self._publishers: dict[str, Publisher] = {}
        self._closables: list = []
        self._threads: list[threading.Thread] = []
        self.stop_event = threading.Event()
        # Callables (topic, payload, stamp_ns, seq) that see every message this node publishes, in
        # publication order: the lockstep simulation records through one, deterministically.
        self.taps: list[Callable[[str, bytes, int, int], None]] = []
        self.send_to_bus = True
        self._token = self.bus.session.liveliness().declare_token(
            self.bus.key(f"{LIVELINESS_PREFIX}/{name}")
        )

    # --- publishing ---------------------------------------------------------------------------
    def publisher(self, name: str) -> Publisher:
        if name not in self._publishers:
            self._publishers[name] = Publisher(self, lookup_topic(name))
        return self._publishers[name]

    def publish(self, name: str, msg: Message, stamp_ns: int | None = None) -> int:
        return self.publisher(name).publish(msg, stamp_ns)

    # --- subscribing --------------------------------------------------------------------------
    def subscribe(self, name: str, callback: Callable[[Received], None]) -> None:
        """Call ``callback(received)`` on a Zenoh thread for every good message of a topic.

        Exceptions in the callback are caught and counted; the callback must be quick (hand heavy
        work to another thread) because it runs on the session's delivery thread.
        """
        t = lookup_topic(name)

        def on_sample(sample: zenoh.Sample) -> None:
            received = self._decode(t, sample)
            if received is None:
                return
            try:
                callback(received)
            except Exception as exc:  # noqa: BLE001 - the boundary: count, report, keep running
                st = self._stats[t.name]
                st.callback_errors += 1
                self._report(t.name, f"callback error: {type(exc).__name__}: {exc}")

        sub = self.bus.session.declare_subscriber(self.bus.key(t.name), on_sample)
        self._closables.append(sub)

    def latest(self, name: str) -> LatestReader:
        reader = LatestReader(self, lookup_topic(name))
        self._closables.append(reader)
        return reader

    def _decode(self, t: Topic, sample: zenoh.Sample) -> Received | None:
        st = self._stats[t.name]
        st.received += 1
        try:
            env = Envelope.decode(sample.attachment.to_bytes() if sample.attachment is not None else None)
            msg = t.message_type()
            msg.ParseFromString(sample.payload.to_bytes())
        except (DecodeError, BadEnvelopeError, ValueError) as exc:
            st.malformed += 1
            self._report(t.name, f"malformed message dropped: {exc}")
            return None
        return Received(t.name, msg, env.stamp_ns, env.seq, env.sender)

    def _report(self, topic_name: str, text: str) -> None:
        self._stats[topic_name].last_error = text
        if topic_name not in self._logged_error:
            self._logged_error.add(topic_name)
            log.warning("%s: %s: %s (further errors on this topic are only counted)",
                        self.name, topic_name, text)

    # --- time -------------------------------------------------------------------------------------
    def every(self, period_s: float, fn: Callable[[], None], name: str | None = None) -> threading.Thread:
        """Run ``fn`` every ``period_s`` of the node's clock on a thread of its own.

        Deadlines advance by whole periods, so a slow call is followed by catch-up calls rather than
        drift; exceptions are counted under the timer's name and the timer keeps going.
        """
        period_ns = nanoseconds(period_s)
        label = name or getattr(fn, "__name__", "timer")

        first_deadline = self.clock.now_ns() + period_ns

        def loop() -> None:
            deadline = first_deadline
            while self.clock.wait_until(deadline, self.stop_event):
                try:
                    fn()
                except Exception as exc:  # noqa: BLE001
                    self._stats[f"timer:{label}"].callback_errors += 1
                    self._report(f"timer:{label}", f"{type(exc).__name__}: {exc}")
                deadline += period_ns
                now = self.clock.now_ns()
                # Far behind on live time (machine suspended, clock stepped): resynchronise instead
                # of a burst of catch-up calls. Simulated time catches up call by call.
                if isinstance(self.clock, WallClock) and deadline < now - 10 * period_ns:
                    deadline = now + period_ns

        th = threading.Thread(target=loop, name=f"{self.name}:{label}", daemon=True)
        th.start()
        self._threads.append(th)
        return th

    # --- lifecycle --------------------------------------------------------------------------------
    def stats(self) -> dict[str, dict[str, int | str]]:
        return {name: vars(st).copy() for name, st in sorted(self._stats.items())}

    def spin(self) -> None:
        """Block until SIGINT/SIGTERM (or :meth:`stop`), then close."""
        install_signal_handlers(self.stop_event)
        try:
            while not self.stop_event.wait(0.2):
                pass
        finally:
            self.close()

    def stop(self) -> None:
        self.stop_event.set()

    def close(self) -> None:
        self.stop_event.set()
        self.clock.wake()
        for th in self._threads:
            th.join(timeout=2.0)
        for c in self._closables:
            try:
                c.close() if hasattr(c, "close") else c.undeclare()
            except Exception:  # noqa: BLE001 - already gone with the session
                pass
        for p in self._publishers.values():
            try:
                p.close()
            except Exception:  # noqa: BLE001
                pass
        try:
            self._token.undeclare()
        except Exception:  # noqa: BLE001
            pass
        if self._owns_bus:
            self.bus.close()


def install_signal_handlers(stop: threading.Event) -> None:
    """SIGINT/SIGTERM set ``stop`` so the node shuts down cleanly (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        return

    def handler(signum, frame) -> None:  # noqa: ARG001
        stop.set()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


__all__ = ["Bus", "Node", "Publisher", "LatestReader", "Received", "TopicStats", "install_signal_handlers",
           "split_key"]
