"""MCAP recordings: writing bus messages unchanged, reading them back typed, recovering cut files.

Channels are protobuf with a FileDescriptorSet schema (or `lcm` with the .lcm text for the robot
link), so a recording is self-describing and opens in Foxglove. Given a :class:`FoxgloveChannels`,
the writer also writes the Foxglove well-known messages derived from each bus message (transforms,
poses, markers, camera images, the tree as text) at the source's log time, so the file shows the run
in Foxglove as it is. The writer flushes a chunk at least every ``flush_period_s`` so a crash loses
at most that much.

A large message (a camera frame, a grid, an image preview) is written in a chunk of its own: the
decision tools read the small messages (poses, trees, commands) and skip the large ones by the
message index that follows each chunk, without decompressing them.
"""

from __future__ import annotations

import fnmatch
import os
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Iterable, Iterator

from google.protobuf.message import DecodeError, Message
from mcap.exceptions import McapError
from mcap.records import Channel, Schema
from mcap.records import Message as McapMessage
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from bus_schemas.registry import TOPICS
from common.foxglove_channels import DERIVED_TYPES, Derived, FoxgloveChannels

PROFILE = "sk8o"
CHUNK_SIZE = 64 * 1024
# A message of at least this size gets a chunk of its own (see the module docstring).
OWN_CHUNK_BYTES = 16 * 1024


class RecordingError(RuntimeError):
    """A recording that cannot be opened or read."""


class McapRecordingWriter:
    """Thread-safe MCAP writer keyed by topic name; one channel per topic."""

    def __init__(self, path: str | Path, chunk_size: int = CHUNK_SIZE, metadata: dict[str, str] | None = None,
                 foxglove: FoxgloveChannels | None = None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[bytes] = open(self.path, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._own_chunk_bytes = min(OWN_CHUNK_BYTES, chunk_size)
        self._writer.start(profile=PROFILE, library="sk8o")
        if metadata:
            self._writer.add_metadata("sk8o", {k: str(v) for k, v in metadata.items()})
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._lock = threading.Lock()
        self.messages = 0
        self.bytes = 0
        self.per_topic: dict[str, int] = {}
        self.foxglove = foxglove
        self.derived_messages = 0  # of self.messages, the Foxglove channels' (not bus messages)
        self.derived_bytes = 0  # of self.bytes, what the Foxglove channels take
        self._derived_seq: dict[str, int] = {}
        self._finished = False

    def _protobuf_channel(self, topic: str, message_type: type[Message]) -> int:
        if topic not in self._channels:
            type_name = message_type.DESCRIPTOR.full_name
            if type_name not in self._schemas:
                fds = build_file_descriptor_set(message_type)
                self._schemas[type_name] = self._writer.register_schema(
                    name=type_name, encoding="protobuf", data=fds.SerializeToString()
                )
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="protobuf", schema_id=self._schemas[type_name]
            )
        return self._channels[topic]

    def _raw_channel(self, topic: str, encoding: str, schema_name: str, schema_encoding: str,
                     schema_data: bytes) -> int:
        if topic not in self._channels:
            key = f"{schema_encoding}:{schema_name}"
            if key not in self._schemas:
                self._schemas[key] = self._writer.register_schema(
                    name=schema_name, encoding=schema_encoding, data=schema_data
                )
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=encoding, schema_id=self._schemas[key]
            )
        return self._channels[topic]

    def write(self, topic_name: str, data: bytes, log_time_ns: int, publish_time_ns: int, seq: int) -> None:
        """Write a registry topic's serialized payload unchanged (and what Foxglove derives from it)."""
        t = TOPICS[topic_name]
        with self._lock:
            if self._finished:
                return
            large = self._begin_large(data)
            channel = self._protobuf_channel(t.name, t.message_type)
            self._add(channel, topic_name, data, log_time_ns, publish_time_ns, seq, large)
            if self.foxglove is not None and self.foxglove.wants(topic_name):
                self._add_derived(self.foxglove.derive_bytes(topic_name, data), log_time_ns, publish_time_ns)

    def write_derived_only(self, topic_name: str, msg: Message, log_time_ns: int, publish_time_ns: int) -> None:
        """Only the Foxglove channels of a message not recorded itself (camera frames between the
        recorded ones: their JPEG previews are a small fraction of the raw frame)."""
        if self.foxglove is None or not self.foxglove.wants(topic_name):
            return
        with self._lock:
            if not self._finished:
                self._add_derived(self.foxglove.derive(topic_name, msg), log_time_ns, publish_time_ns)

    def _add_derived(self, derived: list[Derived], log_time_ns: int, publish_time_ns: int) -> None:
        for d in derived:
            seq = self._derived_seq[d.topic] = self._derived_seq.get(d.topic, 0) + 1
            large = self._begin_large(d.data)
            self._add(self._protobuf_channel(d.topic, d.message_type), d.topic, d.data, log_time_ns,
                      publish_time_ns, seq, large)
            self.derived_messages += 1
            self.derived_bytes += len(d.data)

    @property
    def bus_messages(self) -> int:
        """Messages written as they came (not derived)."""
        return self.messages - self.derived_messages

    def write_raw(self, topic: str, data: bytes, log_time_ns: int, *, encoding: str, schema_name: str,
                  schema_encoding: str, schema_data: bytes, publish_time_ns: int | None = None,
                  seq: int = 0) -> None:
        """Write a non-registry channel (LCM bytes from the robot link, for example)."""
        with self._lock:
            if self._finished:
                return
            large = self._begin_large(data)
            channel = self._raw_channel(topic, encoding, schema_name, schema_encoding, schema_data)
            self._add(channel, topic, data, log_time_ns,
                      log_time_ns if publish_time_ns is None else publish_time_ns, seq, large)

    def _begin_large(self, data: bytes) -> bool:
        """Close the open chunk before a large message, so that message (and its channel's record,
        registered next) starts a chunk of its own. Called before the channel is registered."""
        if len(data) < self._own_chunk_bytes:
            return False
        self._writer.flush()  # type: ignore[no-untyped-call]  # mcap's Writer.flush is unannotated
        return True

    def _add(self, channel: int, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int,
             seq: int, large: bool = False) -> None:
        self._writer.add_message(channel_id=channel, log_time=int(log_time_ns), data=data,
                                 publish_time=int(publish_time_ns), sequence=int(seq) & 0xFFFFFFFF)
        if large:
            self._writer.flush()  # type: ignore[no-untyped-call]  # the large message's chunk ends here
        self.messages += 1
        self.bytes += len(data)
        self.per_topic[topic] = self.per_topic.get(topic, 0) + 1

    def flush(self) -> None:
        """Close the open chunk and push it to the OS, so a crash from now on cannot lose it."""
        with self._lock:
            if not self._finished:
                self._writer.flush()  # type: ignore[no-untyped-call]  # mcap's Writer.flush is unannotated

    def finish(self) -> None:
        with self._lock:
            if self._finished:
                return
            self._finished = True
            self._writer.finish()  # type: ignore[no-untyped-call]  # mcap's Writer.finish is unannotated
            self._file.close()

    def __enter__(self) -> "McapRecordingWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()


@dataclass
class RecordedMessage:
    topic: str
    data: bytes
    log_time_ns: int
    publish_time_ns: int
    seq: int
    message_encoding: str
    schema_name: str

    def decode(self) -> Message:
        """The typed message (registry topics and their derived Foxglove channels); a RecordingError
        for other channels and for bytes that do not parse."""
        t = TOPICS.get(self.topic)
        message_type = t.message_type if t is not None else DERIVED_TYPES.get(self.topic)
        if message_type is None or self.message_encoding != "protobuf":
            raise RecordingError(f"channel {self.topic} ({self.message_encoding}) is not a registry topic")
        msg = message_type()
        try:
            msg.ParseFromString(self.data)
        except DecodeError as exc:
            raise RecordingError(f"malformed {self.topic} message at {self.log_time_ns} ns: {exc}") from exc
        return msg

    def try_decode(self) -> Message | None:
        """The typed message, or None when its bytes do not parse (a forged or garbled publication is
        recorded byte for byte; readers skip and count it instead of refusing the whole file)."""
        try:
            return self.decode()
        except RecordingError:
            return None


def iter_records(path: str | Path, tolerate_truncation: bool = True) -> Iterator[object]:
    """Every complete record of an MCAP file in file order, finished or cut off by a crash."""
    with open(path, "rb") as f:
        reader = StreamReader(f, skip_magic=False)
        try:
            for record in reader.records:
                yield record
        except (McapError, EOFError, ValueError, OSError) as exc:
            if not tolerate_truncation:
                raise RecordingError(f"{path}: recording ends in a damaged record: {exc}") from exc
        except Exception as exc:  # zstd or struct errors surface with various types  # noqa: BLE001
            if not tolerate_truncation:
                raise RecordingError(f"{path}: recording ends in a damaged record: {exc}") from exc


def read_messages(path: str | Path, topics: Iterable[str] | None = None,
                  exclude: Iterable[str] | None = None) -> Iterator[RecordedMessage]:
    """Messages in file order (= log-time order for sk8o's writer), optionally filtered by pattern."""
    if not Path(path).exists():
        raise RecordingError(f"{path}: no such recording")
    include = list(topics or [])
    excl = list(exclude or [])
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    for record in iter_records(path):
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, McapMessage):
            ch = channels.get(record.channel_id)
            if ch is None:
                continue
            if include and not any(fnmatch.fnmatchcase(ch.topic, p) for p in include):
                continue
            if excl and any(fnmatch.fnmatchcase(ch.topic, p) for p in excl):
                continue
            schema = schemas.get(ch.schema_id)
            yield RecordedMessage(ch.topic, record.data, record.log_time, record.publish_time,
                                  record.sequence, ch.message_encoding, schema.name if schema else "")


def recover(broken: str | Path, fixed: str | Path) -> dict[str, int]:
    """Rewrite a recording cut off by a crash into a valid MCAP, keeping every complete message.

    Returns counts: messages kept, channels, and whether the source was already complete.
    """
    broken = Path(broken)
    if not broken.exists():
        raise RecordingError(f"{broken}: no such file")
    if Path(fixed).resolve() == broken.resolve():
        raise RecordingError("write the recovered recording to a new file, not over the broken one")
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    kept = 0
    out = open(fixed, "wb")
    writer = Writer(out, chunk_size=1024 * 1024, compression=CompressionType.ZSTD)
    writer.start(profile=PROFILE, library="sk8o recover")
    new_schema: dict[int, int] = {}
    new_channel: dict[int, int] = {}
    from mcap.records import Metadata

    for record in iter_records(broken):
        if isinstance(record, Schema) and record.id not in schemas:
            schemas[record.id] = record
            new_schema[record.id] = writer.register_schema(record.name, record.encoding, record.data)
        elif isinstance(record, Channel) and record.id not in channels:
            channels[record.id] = record
            new_channel[record.id] = writer.register_channel(
                record.topic, record.message_encoding, new_schema.get(record.schema_id, 0), record.metadata
            )
        elif isinstance(record, Metadata):
            writer.add_metadata(record.name, record.metadata)
        elif isinstance(record, McapMessage) and record.channel_id in new_channel:
            writer.add_message(new_channel[record.channel_id], record.log_time, record.data,
                               record.publish_time, record.sequence)
            kept += 1
    writer.finish()  # type: ignore[no-untyped-call]  # mcap's Writer.finish is unannotated
    out.close()
    return {"messages": kept, "channels": len(channels), "schemas": len(schemas)}


def file_size_mb(path: str | Path) -> float:
    return os.path.getsize(path) / 1e6
