"""Typed publish/subscribe over Zenoh, and the node base every process builds on.

A `Bus` owns one Zenoh session (several nodes in one process share it). A `Node` owns a clock, its
publishers and subscribers and a liveliness token. Decoding goes through the topic registry; a bad
payload or an exception in a callback is caught, logged once per topic, counted in `node.stats()` and
dropped: it never kills the node, and good messages keep flowing.

Nothing on the bus is trusted (docs/architecture.md, Trust on the bus):
- every message says its type in its Zenoh encoding, and a receiver drops (and counts) a message whose
  encoding is not the topic's registered type, before decoding it;
- every message carries the receiver's clock at receipt (`Received.received_ns`), which is what
  freshness is judged on; a node on live time drops a message stamped further in the future than
  `FUTURE_STAMP_TOLERANCE_S`, and measures each sender's clock skew;
- the counters are published on `diagnostics` (about 1 Hz) by every live node.
"""

from __future__ import annotations

import itertools
import logging
import signal
import statistics
import threading
from collections import defaultdict, deque
from dataclasses import dataclass, field
from typing import Callable, Generic, TypeVar

import zenoh
from foxglove_schemas_protobuf.Log_pb2 import Log
from google.protobuf.message import DecodeError, Message

from bus.config import BusConfig
from bus.envelope import BadEnvelopeError
from bus.envelope import pack as pack_envelope
from bus.envelope import unpack as unpack_envelope
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import Rate, Topic, key_expr, split_key
from bus_schemas.registry import topic as lookup_topic
from common.clock import FUTURE_STAMP_TOLERANCE_S, Clock, WallClock, nanoseconds
from common.received import Received

log = logging.getLogger("sk8o.bus")

M = TypeVar("M", bound=Message)

LIVELINESS_PREFIX = "@alive"

# A sender whose stamps differ from this node's clock by more than this (smoothed) gets a warning
# in the diagnostics and one `log` line: freshness is judged on receipt, but a skewed clock means
# every data timestamp from that machine is off by as much.
SKEW_WARN_S = 0.25
DIAGNOSTICS_PERIOD_S = 1.0


@dataclass
class TopicStats:
    """What happened to one topic in this node; the drops are counted by reason."""

    published: int = 0
    received: int = 0
    malformed: int = 0
    wrong_type: int = 0
    future_stamp: int = 0
    refused: int = 0  # well-formed but refused by a check of its contents or its sender
    callback_errors: int = 0
    skipped: int = 0  # received, then superseded by a newer message before it was processed
    last_error: str = ""

    @property
    def dropped(self) -> int:
        return self.malformed + self.wrong_type + self.future_stamp + self.refused


@dataclass
class SenderSkew:
    """(sender stamp - own clock at receipt) for one sender, the median of its last messages.

    Includes the transport delay. A median shrugs off a few delayed, replayed or forged messages
    (one stamped 30 s ahead must not make a good clock look skewed) and follows a real skew within
    a dozen messages.
    """

    recent: deque = field(default_factory=lambda: deque(maxlen=25))  # ns: converted only when read
    samples: int = 0
    warned: bool = False

    def add(self, skew_s: float) -> None:
        self.add_ns(int(skew_s * 1e9))

    def add_ns(self, skew_ns: int) -> None:
        """Per received message: kept to an append (the median is taken when diagnostics ask)."""
        self.samples += 1
        self.recent.append(skew_ns)

    @property
    def skew_s(self) -> float:
        return float(statistics.median(self.recent)) / 1e9 if self.recent else 0.0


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
    """application/protobuf with the message's full name: the receiver checks it before decoding."""
    return zenoh.Encoding.APPLICATION_PROTOBUF.with_schema(t.type_name)


_ENCODINGS: dict[str, str] = {}


def expected_encoding(t: Topic) -> str:
    """The encoding text a message of topic ``t`` must carry."""
    text = _ENCODINGS.get(t.name)
    if text is None:
        text = _ENCODINGS[t.name] = str(encoding_for(t))
    return text


_ENCODING_OBJECTS: dict[str, zenoh.Encoding] = {}


def expected_encoding_object(t: Topic) -> zenoh.Encoding:
    """The same as a Zenoh Encoding: comparing objects skips formatting the sample's as text."""
    enc = _ENCODING_OBJECTS.get(t.name)
    if enc is None:
        enc = _ENCODING_OBJECTS[t.name] = encoding_for(t)
    return enc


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
        self._next_seq = itertools.count(1).__next__  # atomic under the GIL: no lock per message
        self._sender = node.name.encode("utf-8")
        self._stats = node._stats[t.name]

    def publish(self, msg: M, stamp_ns: int | None = None, tapped: bool = True) -> int:
        """Send ``msg``; returns its sequence number. ``tapped=False`` keeps it from the node's taps
        (an in-process recording that keeps only some camera frames)."""
        if not isinstance(msg, self.topic.message_type):
            raise TypeError(
                f"topic {self.topic.name} carries {self.topic.type_name}, not {type(msg).__name__}"
            )
        payload = msg.SerializeToString()
        return self.publish_bytes(payload, stamp_ns, tapped=tapped)

    def publish_bytes(self, payload: bytes, stamp_ns: int | None = None, seq: int | None = None,
                      tapped: bool = True) -> int:
        """Send an already serialized payload (replay keeps the recorded bytes unchanged)."""
        own_seq = self._next_seq()
        seq = own_seq if seq is None else seq
        node = self._node
        stamp = node.clock.now_ns() if stamp_ns is None else int(stamp_ns)
        if node.send_to_bus:
            self._pub.put(payload, attachment=pack_envelope(stamp, seq, self._sender))
        self._stats.published += 1
        if tapped and node.taps:
            for tap in node.taps:
                tap(self.topic.name, payload, stamp, seq)
        return seq

    def matching(self) -> bool:
        """True when at least one subscriber matches this publisher."""
        # zenoh's stub says bool; at runtime this is a MatchingStatus with a .matching field
        return bool(self._pub.matching_status.matching)  # type: ignore[attr-defined]

    def close(self) -> None:
        self._pub.undeclare()


class LatestReader(Generic[M]):
    """The newest message of a latest-value topic, through a ring of one (never stalls the session)."""

    def __init__(self, node: "Node", t: Topic) -> None:
        self._node = node
        self.topic = t
        self._sub = node.bus.session.declare_subscriber(node.bus.key(t.name), zenoh.handlers.RingChannel(1))
        # Note: the receipt time of a ring-buffered sample is when it is taken, which can only make
        # it look older than it is: never fresher.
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

    def __init__(self, name: str, bus: Bus | None = None, clock: Clock | None = None,
                 owns_bus: bool | None = None) -> None:
        """``owns_bus``: close the bus with the node (default: when the node opened it itself)."""
        self.name = name
        self._owns_bus = bus is None if owns_bus is None else owns_bus
        self.bus = bus or Bus()
        self.clock = clock or WallClock()
        self._stats: dict[str, TopicStats] = defaultdict(TopicStats)
        self._skews: dict[str, SenderSkew] = defaultdict(SenderSkew)
        self._judges_stamps = isinstance(self.clock, WallClock)
        self._future_tolerance_ns = nanoseconds(FUTURE_STAMP_TOLERANCE_S)
        self.timer_overruns = 0  # timer calls that ran past the next deadline
        self._started_ns = self.clock.now_ns()
        self._diagnostics_started = False
        self._reported_drops: dict[str, int] = {}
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
    def subscribe(self, name: str, callback: Callable[[Received], None], only_senders: bool = False) -> None:
        """Call ``callback(received)`` on a Zenoh thread for every good message of a topic.

        Exceptions in the callback are caught and counted; the callback must be quick (hand heavy
        work to another thread) because it runs on the session's delivery thread. ``only_senders``:
        refuse (and count) messages from senders the registry does not list for the topic.
        """
        t = lookup_topic(name)
        senders = t.senders if only_senders else ()
        st = self._stats[t.name]

        def on_sample(sample: zenoh.Sample) -> None:
            received = self._decode(t, sample, st)
            if received is None:
                return
            if senders and received.sender not in senders:
                self.refuse(t.name, f"sender '{received.sender}' may not publish {t.name} "
                                    f"(allowed: {', '.join(senders)})")
                return
            try:
                callback(received)
            except Exception as exc:  # noqa: BLE001 - the boundary: count, report, keep running
                st.callback_errors += 1
                self._report(t.name, f"callback error: {type(exc).__name__}: {exc}")

        sub = self.bus.session.declare_subscriber(self.bus.key(t.name), on_sample)
        self._closables.append(sub)

    def latest(self, name: str) -> LatestReader:
        reader: LatestReader[Message] = LatestReader(self, lookup_topic(name))
        self._closables.append(reader)
        return reader

    def _decode(self, t: Topic, sample: zenoh.Sample, st: TopicStats | None = None) -> Received | None:
        """The typed message of a sample, or None (counted) when it is not one of ``t``'s.

        On every message of every node: the encoding is compared as a Zenoh object (no text) and
        the envelope unpacked to a tuple (no dataclass), which keeps sk8o's share of a pose's trip
        small next to the transport's (benchmarks/bus_latency.py).
        """
        received_ns = self.clock.now_ns()
        if st is None:
            st = self._stats[t.name]
        st.received += 1
        if sample.encoding != expected_encoding_object(t):
            st.wrong_type += 1
            self._report(t.name, f"message of type '{sample.encoding}' dropped: the topic carries "
                                 f"'{expected_encoding(t)}'")
            return None
        attachment = sample.attachment
        try:
            stamp_ns, seq, sender = unpack_envelope(attachment.to_bytes() if attachment is not None else None)
            msg = t.message_type()
            msg.ParseFromString(sample.payload.to_bytes())
        except (DecodeError, BadEnvelopeError, ValueError) as exc:
            st.malformed += 1
            self._report(t.name, f"malformed message dropped: {exc}")
            return None
        if self._judges_stamps and sender != self.name:
            ahead_ns = stamp_ns - received_ns
            self._skews[sender or "?"].add_ns(ahead_ns)
            if ahead_ns > self._future_tolerance_ns:
                st.future_stamp += 1
                self._report(t.name, f"message from '{sender}' stamped {ahead_ns / 1e9:.2f} s in the "
                                     f"future dropped (tolerance {FUTURE_STAMP_TOLERANCE_S:g} s)")
                return None
        return Received(t.name, msg, stamp_ns, seq, sender, received_ns)

    def refuse(self, topic_name: str, why: str) -> None:
        """Count a well-formed message that a check of its contents or sender refused."""
        self._stats[topic_name].refused += 1
        self._report(topic_name, f"refused: {why}")

    def count_skipped(self, topic_name: str, count: int) -> None:
        """``count`` messages of a newest-only input were never processed (a newer one came first)."""
        if count > 0:
            self._stats[topic_name].skipped += count

    def _report(self, topic_name: str, text: str) -> None:
        self._stats[topic_name].last_error = text
        if topic_name not in self._logged_error:
            self._logged_error.add(topic_name)
            log.warning("%s: %s: %s (further errors on this topic are only counted)",
                        self.name, topic_name, text)

    # --- time -------------------------------------------------------------------------------------
    def every(self, period_s: float, fn: Callable[[], object], name: str | None = None) -> threading.Thread:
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
                if now > deadline:  # the call ran past the next deadline: an overrun
                    self.timer_overruns += 1
                # Far behind on live time (machine suspended, clock stepped): resynchronise instead
                # of a burst of catch-up calls. Simulated time catches up call by call.
                if isinstance(self.clock, WallClock) and deadline < now - 10 * period_ns:
                    deadline = now + period_ns

        th = threading.Thread(target=loop, name=f"{self.name}:{label}", daemon=True)
        th.start()
        self._threads.append(th)
        return th

    # --- diagnostics ------------------------------------------------------------------------------
    def skews(self) -> dict[str, float]:
        """Smoothed clock skew per sender in seconds (live-time nodes only)."""
        return {sender: sk.skew_s for sender, sk in sorted(self._skews.items())}

    def diagnostics(self) -> m.NodeDiagnostics:
        """This node's counters as a `diagnostics` message; warnings for skew and for new drops."""
        now = self.clock.now_ns()
        d = m.NodeDiagnostics(node=self.name, uptime_s=(now - self._started_ns) / 1e9,
                              tick_overruns=self.overruns())
        d.timestamp.FromNanoseconds(now)
        for name, st in sorted(self._stats.items()):
            d.topics.add(topic=name, published=st.published, received=st.received, malformed=st.malformed,
                         wrong_type=st.wrong_type, future_stamp=st.future_stamp, refused=st.refused,
                         callback_errors=st.callback_errors, last_error=st.last_error[:200],
                         skipped=st.skipped)
            dropped = st.dropped + st.callback_errors
            if dropped > self._reported_drops.get(name, 0):
                d.warnings.append(f"{name}: {dropped - self._reported_drops.get(name, 0)} dropped since the "
                                  f"last report ({st.last_error[:120]})")
                self._reported_drops[name] = dropped
        for sender, sk in sorted(self._skews.items()):
            d.skews.add(sender=sender, skew_s=sk.skew_s, samples=sk.samples)
            d.max_abs_skew_s = max(d.max_abs_skew_s, abs(sk.skew_s))
            if abs(sk.skew_s) > SKEW_WARN_S and sk.samples >= 5:
                text = (f"clock skew: '{sender}' stamps are {sk.skew_s:+.2f} s from this node's clock "
                        f"(warning above {SKEW_WARN_S:g} s)")
                d.warnings.append(text)
                if not sk.warned:
                    sk.warned = True
                    self.log_warning(text)
        return d

    def overruns(self) -> int:
        """Periodic work that did not finish in its period (a node with its own measure overrides this)."""
        return self.timer_overruns

    def publish_diagnostics(self) -> None:
        self.publish("diagnostics", self.diagnostics())

    def start_diagnostics(self, period_s: float = DIAGNOSTICS_PERIOD_S) -> None:
        """Publish `diagnostics` every ``period_s`` (live processes; a lockstep run publishes its own)."""
        if not self._diagnostics_started:
            self._diagnostics_started = True
            self.every(period_s, self.publish_diagnostics, name="diagnostics")

    def log_warning(self, text: str) -> None:
        """A warning in this process's log and on the bus's `log` topic."""
        log.warning("%s: %s", self.name, text)
        line = Log(level=Log.WARNING, message=text, name=self.name)
        line.timestamp.FromNanoseconds(self.clock.now_ns())
        try:
            self.publish("log", line)
        except Exception:  # noqa: BLE001 - a closing session must not turn a warning into an error
            pass

    # --- lifecycle --------------------------------------------------------------------------------
    def stats(self) -> dict[str, dict[str, int | str]]:
        return {name: vars(st).copy() for name, st in sorted(self._stats.items())}

    def spin(self) -> None:
        """Publish diagnostics and block until SIGINT/SIGTERM (or :meth:`stop`), then close."""
        self.start_diagnostics()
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


__all__ = ["Bus", "Node", "Publisher", "LatestReader", "Received", "SKEW_WARN_S", "TopicStats",
           "install_signal_handlers", "split_key"]
