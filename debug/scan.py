"""One selective pass over a recording: every topic counted, only the wanted topics kept.

Camera frames are the bulk of a recording; the decision tools count them and never decode them, which
keeps a 10-minute recording's inspection well under the time of reading its frames.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from mcap.records import Channel, Message as McapMessage, Metadata, Schema

from bus.recording import RecordedMessage, RecordingError, iter_records


@dataclass
class TopicCount:
    topic: str
    schema_name: str
    message_encoding: str
    count: int = 0
    first_ns: int = 0
    last_ns: int = 0
    bytes: int = 0

    @property
    def rate_hz(self) -> float:
        span_s = (self.last_ns - self.first_ns) / 1e9
        return (self.count - 1) / span_s if self.count > 1 and span_s > 0 else 0.0


@dataclass
class ScannedRecording:
    """What one pass found: metadata, per-topic counts and the kept messages in file order."""

    path: Path
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    topics: dict[str, TopicCount] = field(default_factory=dict)
    messages: list[RecordedMessage] = field(default_factory=list)
    start_ns: int = 0
    end_ns: int = 0

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) / 1e9

    def rel_s(self, log_time_ns: int) -> float:
        """Seconds since the recording's first message (the time base of every debug tool)."""
        return (log_time_ns - self.start_ns) / 1e9

    def of(self, topic: str) -> list[RecordedMessage]:
        return [r for r in self.messages if r.topic == topic]

    @property
    def sk8o_metadata(self) -> dict[str, str]:
        return self.metadata.get("sk8o", {})


def scan(path: str | Path, keep: Iterable[str] = ()) -> ScannedRecording:
    """Read ``path`` once (finished or cut off), keeping messages of topics matching ``keep``."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such recording")
    patterns = list(keep)
    out = ScannedRecording(path)
    schemas: dict[int, Schema] = {}
    channels: dict[int, tuple[Channel, TopicCount, bool]] = {}
    first = True
    for record in iter_records(path):
        if isinstance(record, McapMessage):
            entry = channels.get(record.channel_id)
            if entry is None:
                continue
            ch, counted, kept = entry
            t = record.log_time
            if counted.count == 0:
                counted.first_ns = t
            counted.count += 1
            counted.last_ns = t
            counted.bytes += len(record.data)
            if first:
                out.start_ns = out.end_ns = t
                first = False
            else:
                out.start_ns = min(out.start_ns, t)
                out.end_ns = max(out.end_ns, t)
            if kept:
                out.messages.append(RecordedMessage(ch.topic, record.data, t, record.publish_time,
                                                    record.sequence, ch.message_encoding,
                                                    counted.schema_name))
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel) and record.id not in channels:
            schema = schemas.get(record.schema_id)
            counted = out.topics.setdefault(record.topic, TopicCount(
                record.topic, schema.name if schema else "", record.message_encoding))
            kept = any(fnmatch.fnmatchcase(record.topic, p) for p in patterns)
            channels[record.id] = (record, counted, kept)
        elif isinstance(record, Metadata):
            out.metadata[record.name] = dict(record.metadata)
    if first and not out.topics:
        raise RecordingError(f"{path}: not an MCAP recording with messages (empty or damaged at the start)")
    return out
