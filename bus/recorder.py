"""The recorder: every message on sk8o/<robot>/** into an MCAP file, bytes unchanged.

Samples arrive on a Zenoh thread and are handed to a writer thread through a queue, so a slow disk
never stalls the session. The open chunk is flushed at least every ``flush_period_s`` (default 0.5 s):
a SIGKILL loses at most that much. Log times follow the bus's `clock` when one ticks (a simulation or
a replay: bus/bus_time.py), so they agree with the messages' header stamps; the Foxglove channels
derived from the messages (common/foxglove_channels.py) are written beside them unless ``foxglove``
is off.
"""

from __future__ import annotations

import fnmatch
import logging
import queue
import threading
import time
from pathlib import Path
from typing import Callable, Iterable

import zenoh

from bus.bus_time import BusTime
from bus.envelope import BadEnvelopeError, Envelope
from bus.node import Node, expected_encoding
from bus_schemas.registry import TOPICS, split_key
from common.foxglove_channels import FoxgloveChannels
from common.recording import McapRecordingWriter

log = logging.getLogger("sk8o.recorder")


class Recorder:
    """Records a robot's topics from a node's session until :meth:`close`."""

    def __init__(self, node: Node, path: str | Path, topics: Iterable[str] | None = None,
                 flush_period_s: float = 0.5, metadata: dict[str, str] | None = None,
                 foxglove: bool = True) -> None:
        self.node = node
        self.patterns = list(topics or [])
        self.time = BusTime(node.clock)
        self.writer = McapRecordingWriter(path, metadata={"robot": node.bus.robot, **(metadata or {})},
                                          foxglove=FoxgloveChannels() if foxglove else None)
        self.flush_period_s = flush_period_s
        self.skipped = 0
        self.wrong_type = 0  # messages whose encoding is not their topic's type: never written
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self._limit: tuple[int, threading.Event] | None = None
        self._thread = threading.Thread(target=self._run, name="recorder-writer", daemon=True)
        self._thread.start()
        key = f"sk8o/{node.bus.robot}/**"
        self._sub = node.bus.session.declare_subscriber(key, self._on_sample)

    def wanted(self, topic_name: str) -> bool:
        return not self.patterns or any(fnmatch.fnmatchcase(topic_name, p) for p in self.patterns)

    def _on_sample(self, sample: zenoh.Sample) -> None:
        try:
            _, name = split_key(str(sample.key_expr))
            if name not in TOPICS or not self.wanted(name):
                self.skipped += 1
                return
            if str(sample.encoding) != expected_encoding(TOPICS[name]):
                # The channel's schema is the topic's: a foreign type would make the file undecodable.
                self.wrong_type += 1
                self.node._stats[name].wrong_type += 1
                return
            att = sample.attachment.to_bytes() if sample.attachment is not None else None
            try:
                env = Envelope.decode(att)
            except BadEnvelopeError:
                env = Envelope(0, 0)
            payload = sample.payload.to_bytes()
            self.time.observe(name, payload)
            self._queue.put((name, payload, self.time.now_ns(), env))
        except Exception as exc:  # noqa: BLE001 - never let one sample kill the recorder
            self.skipped += 1
            log.debug("sample skipped: %s", exc)

    def limit(self, max_messages: int, reached: threading.Event) -> None:
        """Stop recording after ``max_messages`` and set ``reached`` once they are written."""
        self._limit = (max_messages, reached)

    def write_direct(self, name: str, data: bytes, stamp_ns: int, seq: int) -> None:
        """Record a message that did not come through Zenoh (in-process producers)."""
        self._queue.put((name, data, self.time.now_ns(), Envelope(stamp_ns, seq)))

    def _run(self) -> None:
        last_flush = time.monotonic()
        while True:
            try:
                item = self._queue.get(timeout=0.05)
            except queue.Empty:
                item = None
            if item is not None:
                name, data, log_ns, env = item
                if self._limit is None or self.writer.bus_messages < self._limit[0]:
                    self.writer.write(name, data, log_ns, env.stamp_ns or log_ns, env.seq)
                    if self._limit is not None and self.writer.bus_messages >= self._limit[0]:
                        self._limit[1].set()
            now = time.monotonic()
            if now - last_flush >= self.flush_period_s:
                self.writer.flush()
                last_flush = now
            if self._stop.is_set() and self._queue.empty():
                return

    def drain(self, timeout_s: float = 5.0) -> bool:
        """Wait until everything received so far is written (used before closing)."""
        deadline = time.monotonic() + timeout_s
        while not self._queue.empty() and time.monotonic() < deadline:
            time.sleep(0.01)
        return self._queue.empty()

    def status(self) -> str:
        return (f"recording {self.writer.path.name}: {self.writer.bus_messages} msgs "
                f"(+{self.writer.derived_messages} Foxglove), "
                f"{self.writer.bytes / 1e6:.1f} MB, {len(self.writer.per_topic)} topics")

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except Exception:  # noqa: BLE001
            pass
        self._stop.set()
        self._thread.join(timeout=10.0)
        self.writer.finish()


def run_recorder(node: Node, path: str | Path, topics: Iterable[str] | None,
                 status: Callable[[str], None] | None = None, duration_s: float | None = None,
                 max_messages: int | None = None, foxglove: bool = True,
                 metadata: dict[str, str] | None = None) -> Recorder:
    """Record until SIGINT/SIGTERM, ``duration_s`` of wall time, or ``max_messages`` written.

    ``metadata`` joins the file's "sk8o" metadata record (what a rerun needs: common.run_metadata)."""
    from bus.node import install_signal_handlers

    rec = Recorder(node, path, topics, foxglove=foxglove, metadata=metadata)
    if max_messages is not None:
        rec.limit(max_messages, node.stop_event)
    install_signal_handlers(node.stop_event)
    start = time.monotonic()
    try:
        while not node.stop_event.wait(0.5):
            if status:
                status(rec.status())
            if duration_s is not None and time.monotonic() - start >= duration_s:
                break
    finally:
        rec.close()
    return rec
