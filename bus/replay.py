"""Replay: a recording's messages back on the bus, in recorded order, on the recorded clock.

Bytes, stamps and sequence numbers go out unchanged, so a subscriber cannot tell a replay from the
live run except by the envelope's sender. Every topic publishes with BLOCK congestion control: a
faster-than-real-time replay slows down rather than drops (a latest-value subscriber still keeps only
its newest message, on its own side). The `clock` topic carries the recorded time before each new
instant, so nodes on a ReplayClock follow it; a recorded `clock` channel is replaced by this one.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from bus.node import Node, Publisher
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import TOPICS
from common.clock import ReplayClock
from common.recording import RecordedMessage, RecordingError, read_messages

log = logging.getLogger("sk8o.replay")

CLOCK_TOPIC = "clock"
MAX_WAIT_S = 0.1  # one real wait, so pause/stop requests are noticed at once


class ReplayError(RecordingError):
    """A replay that cannot start (bad options, no subscriber, nothing to replay)."""


@dataclass
class ReplayOptions:
    rate: float = 1.0
    loop: bool = False
    start_offset_s: float = 0.0
    duration_s: float | None = None
    topics: Sequence[str] = ()
    exclude: Sequence[str] = ()
    start_paused: bool = False
    wait_for_subscribers_s: float | None = 10.0  # None: do not wait
    publish_clock: bool = True

    def check(self) -> None:
        if not self.rate > 0:
            raise ReplayError(f"--rate must be positive, got {self.rate}")
        if self.start_offset_s < 0:
            raise ReplayError(f"--start-offset must be >= 0 s, got {self.start_offset_s}")
        if self.duration_s is not None and self.duration_s <= 0:
            raise ReplayError(f"--duration must be positive, got {self.duration_s}")


@dataclass
class ReplayStats:
    published: int = 0
    per_topic: dict[str, int] = field(default_factory=dict)
    skipped_channels: set[str] = field(default_factory=set)
    loops: int = 0
    clock_ticks: int = 0
    last_log_time_ns: int = 0
    wall_s: float = 0.0


class Replayer:
    """Plays one recording on a node's session; pause/resume/step/stop from any thread."""

    def __init__(self, node: Node, path: str | Path, options: ReplayOptions | None = None) -> None:
        self.node = node
        self.path = Path(path)
        self.options = options or ReplayOptions()
        self.options.check()
        if not self.path.exists():
            raise ReplayError(f"{self.path}: no such recording")
        self.stats = ReplayStats()
        self._cond = threading.Condition()
        self._paused = self.options.start_paused
        self._steps = 0
        self._stopped = False
        self._anchor: tuple[int, float] | None = None  # (log time ns, monotonic s) of the pace
        self._publishers: dict[str, Publisher] = {}
        self._last_clock_ns: int | None = None

    # --- control (thread-safe) -----------------------------------------------------------------
    @property
    def paused(self) -> bool:
        return self._paused

    def pause(self) -> None:
        with self._cond:
            self._paused = True
            self._cond.notify_all()
        self._publish_clock(self._last_clock_ns, force=True)

    def resume(self) -> None:
        with self._cond:
            self._paused = False
            self._anchor = None  # pace restarts from the next message, no burst of catch-up
            self._cond.notify_all()

    def toggle(self) -> None:
        self.resume() if self._paused else self.pause()

    def step(self) -> None:
        """While paused: publish the next message only."""
        with self._cond:
            self._steps += 1
            self._cond.notify_all()

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify_all()

    # --- playing ----------------------------------------------------------------------------------
    def publisher(self, topic_name: str) -> Publisher:
        if topic_name not in self._publishers:
            self._publishers[topic_name] = Publisher(self.node, TOPICS[topic_name], block=True)
        return self._publishers[topic_name]

    def _selection(self) -> list[str]:
        """Registry topics of the recording that pass the filters (publishers declared up front)."""
        names: list[str] = []
        for r in self._messages():
            if r.topic not in names:
                names.append(r.topic)
        return names

    def _messages(self):
        for r in read_messages(self.path, self.options.topics or None, self.options.exclude or None):
            if r.topic == CLOCK_TOPIC and self.options.publish_clock:
                continue
            if r.topic not in TOPICS or r.message_encoding != "protobuf":
                self.stats.skipped_channels.add(r.topic)
                continue
            yield r

    def wait_for_subscribers(self, topics: Sequence[str], timeout_s: float) -> bool:
        """Block until some subscriber matches one of the replayed topics (or the clock)."""
        matched = threading.Event()
        pubs = [self.publisher(t) for t in topics]
        listeners = [p._pub.declare_matching_listener(lambda s: matched.set() if s.matching else None)
                     for p in pubs]
        try:
            if any(p.matching() for p in pubs):
                return True
            return matched.wait(timeout_s)
        finally:
            for listener in listeners:
                listener.undeclare()

    def run(self) -> ReplayStats:
        """Play until the end (or forever with loop, until stop()); returns what was published."""
        started = time.monotonic()
        topics = self._selection()
        if not topics:
            raise ReplayError(f"{self.path}: no registry topics to replay with these --topics/--exclude")
        if self.options.publish_clock:
            topics.append(CLOCK_TOPIC)
        if self.options.wait_for_subscribers_s is not None:
            if not self.wait_for_subscribers(topics, self.options.wait_for_subscribers_s):
                raise ReplayError(f"no subscriber for any of {len(topics)} replayed topics within "
                                  f"{self.options.wait_for_subscribers_s:.0f} s (is anything listening on this bus?)")
        while not self._stopped:
            played = self._play_once()
            self.stats.loops += 1
            if not self.options.loop or played == 0:
                break
            with self._cond:
                self._anchor = None
        self.stats.wall_s = time.monotonic() - started
        return self.stats

    def _recording_start_ns(self) -> int | None:
        """Log time of the recording's first message: offsets count from it, whatever the filters
        (the same time base as `sk8o inspect`)."""
        for r in read_messages(self.path):
            return r.log_time_ns
        return None

    def _play_once(self) -> int:
        first_ns = self._recording_start_ns()
        played = 0
        offset_ns = int(self.options.start_offset_s * 1e9)
        duration_ns = None if self.options.duration_s is None else int(self.options.duration_s * 1e9)
        for r in self._messages():
            if first_ns is None:
                first_ns = r.log_time_ns
            if r.log_time_ns < first_ns + offset_ns:
                continue
            if duration_ns is not None and r.log_time_ns > first_ns + offset_ns + duration_ns:
                break
            if not self._wait_turn(r.log_time_ns):
                break
            self._publish(r)
            played += 1
        return played

    def _wait_turn(self, log_time_ns: int) -> bool:
        """Wait until this message is due (rate, pause, step); False when stopped."""
        with self._cond:
            while not self._stopped:
                if self._paused:
                    if self._steps > 0:
                        self._steps -= 1
                        self._anchor = None
                        return True
                    self._cond.wait(MAX_WAIT_S)
                    continue
                if self._anchor is None:
                    self._anchor = (log_time_ns, time.monotonic())
                    return True
                due_s = self._anchor[1] + (log_time_ns - self._anchor[0]) / 1e9 / self.options.rate
                remaining_s = due_s - time.monotonic()
                if remaining_s <= 0:
                    return True
                self._cond.wait(min(remaining_s, MAX_WAIT_S))
            return False

    def _publish(self, r: RecordedMessage) -> None:
        self._publish_clock(r.log_time_ns)
        self.publisher(r.topic).publish_bytes(r.data, r.publish_time_ns, r.seq)
        self.stats.published += 1
        self.stats.per_topic[r.topic] = self.stats.per_topic.get(r.topic, 0) + 1
        self.stats.last_log_time_ns = r.log_time_ns

    def _publish_clock(self, log_time_ns: int | None, force: bool = False) -> None:
        if not self.options.publish_clock or log_time_ns is None:
            return
        if log_time_ns == self._last_clock_ns and not force:
            return
        self._last_clock_ns = log_time_ns
        tick = m.ClockTick(rate=self.options.rate, paused=self._paused)
        tick.now.FromNanoseconds(log_time_ns)
        self.publisher(CLOCK_TOPIC).publish_bytes(tick.SerializeToString(), log_time_ns)
        self.stats.clock_ticks += 1

    def close(self) -> None:
        for p in self._publishers.values():
            try:
                p.close()
            except Exception:  # noqa: BLE001 - already gone with the session
                pass
        self._publishers.clear()


def follow_clock(node: Node, clock: ReplayClock) -> None:
    """Keep ``clock`` on the replayed time: every `clock` message sets it (jumps back on loop or seek)."""

    def on_tick(received) -> None:
        clock.set_ns(received.msg.now.ToNanoseconds())

    node.subscribe(CLOCK_TOPIC, on_tick)


__all__ = ["Replayer", "ReplayOptions", "ReplayStats", "ReplayError", "follow_clock"]
