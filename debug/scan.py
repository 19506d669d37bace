"""One selective pass over a recording: every topic counted, only the wanted topics kept.

Camera frames are the bulk of a recording; the decision tools count them and never decode them, which
keeps a 10-minute recording's inspection well under the time of reading its frames. A zstd chunk is
decompressed only as far as its records are needed: the frame that closes a live recording's chunk is
counted from its header, and the rest of it is not decompressed. A finished recording's channels are
read from its summary first; then a chunk holding only topics not kept (sk8o writes each large
message in a chunk of its own) is counted from the message index that follows it and never
decompressed at all. The MCAP data section is walked
here with struct offsets on a memory map (the mcap package's StreamReader parses every field of every
record in Python, about four times slower on camera-heavy files). A record cut off by a crash ends
the walk: the file reads up to its last complete record, finished or not.
"""

from __future__ import annotations

import fnmatch
import mmap
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

import zstandard

from common.recording import RecordedMessage, RecordingError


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


MAGIC = b"\x89MCAP0\r\n"
OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_MESSAGE_INDEX, OP_METADATA, OP_DATA_END = (
    0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x0C, 0x0F)
_FOOTER_SIZE = 1 + 8 + 20  # opcode, length, summary start, summary offset start, crc
_HEAD = struct.Struct("<BQ")
_MSG = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_INDEX_ENTRY = struct.Struct("<QQ")
# A chunk up to this size is decompressed whole: zstd decodes 128 KiB blocks, so streaming saves nothing.
_WHOLE_CHUNK_BYTES = 256 * 1024  # log time, record offset in the uncompressed chunk


def _string(buf, at: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, at)
    return bytes(buf[at + 4:at + 4 + n]).decode("utf-8"), at + 4 + n


def _string_map(buf, at: int) -> tuple[dict[str, str], int]:
    (n,) = _U32.unpack_from(buf, at)
    out: dict[str, str] = {}
    pos, end = at + 4, at + 4 + n
    while pos < end:
        key, pos = _string(buf, pos)
        value, pos = _string(buf, pos)
        out[key] = value
    return out, end


def _records(buf, start: int, end: int) -> Iterator[tuple[int, int, int]]:
    """(opcode, body start, body end) of each complete record in buf[start:end]."""
    pos = start
    while pos + 9 <= end:
        op, length = _HEAD.unpack_from(buf, pos)
        body = pos + 9
        if body + length > end:
            return
        yield op, body, body + length
        pos = body + length


class _StopWalk(Exception):
    """The caller's time limit was passed: the rest of the file is not needed."""


class _Walker:
    def __init__(self, out: ScannedRecording, patterns: list[str], until_s: float | None = None) -> None:
        self.out = out
        self.until_ns = None if until_s is None else int(until_s * 1e9)
        self.patterns = patterns
        self.schema_names: dict[int, str] = {}
        self.channels: dict[int, tuple[str, str, TopicCount, bool]] = {}
        self.first = True
        self.skipping = False  # some channel's messages are not kept: chunks are decompressed as needed
        # Every channel is known from the summary: a chunk's message index alone can tell it holds
        # nothing wanted (a chunk can carry another channel's record, so without the summary it cannot).
        self.channels_from_summary = False
        self._zstd = zstandard.ZstdDecompressor()

    def walk(self, buf, start: int, end: int, top: bool) -> None:
        """Handle each complete record in buf[start:end] (as ``_records`` yields them, in a plain loop:
        this runs once per record of every kept chunk)."""
        out = self.out
        head = _HEAD
        pos = start
        while pos + 9 <= end:
            op, length = head.unpack_from(buf, pos)
            a = pos + 9
            b = a + length
            if b > end:
                return
            pos = b
            if op == OP_MESSAGE:
                self._message(buf, a, b)
            elif op == OP_CHUNK and top:
                self._chunk(buf, a, b)
            elif op == OP_CHANNEL:
                self._channel(buf, a)
            elif op == OP_SCHEMA:
                (schema_id,) = _U16.unpack_from(buf, a)
                self.schema_names[schema_id], _ = _string(buf, a + 2)
            elif op == OP_METADATA:
                name, at = _string(buf, a)
                out.metadata[name], _ = _string_map(buf, at)
            elif op in (OP_DATA_END, OP_FOOTER) and top:
                return

    def _message(self, buf, a: int, b: int) -> None:
        """Count a message record (body buf[a:b]); keep a copy of its data when its topic is kept.

        Only the message header (the first _MSG.size bytes) is read unless the topic is kept.
        """
        channel_id, seq, log_ns, pub_ns = _MSG.unpack_from(buf, a)
        entry = self.channels.get(channel_id)
        if entry is None:
            return
        self._count(entry[2], log_ns, b - a - _MSG.size)
        if entry[3]:
            self.out.messages.append(RecordedMessage(entry[0], bytes(buf[a + _MSG.size:b]), log_ns, pub_ns, seq,
                                                     entry[1], entry[2].schema_name))

    def _count(self, counted: TopicCount, log_ns: int, payload_bytes: int) -> None:
        out = self.out
        if counted.count == 0:
            counted.first_ns = log_ns
        counted.count += 1
        counted.last_ns = log_ns
        counted.bytes += payload_bytes
        if self.first:
            out.start_ns = out.end_ns = log_ns
            self.first = False
        else:
            if log_ns < out.start_ns:
                out.start_ns = log_ns
            if log_ns > out.end_ns:
                out.end_ns = log_ns
            if self.until_ns is not None and log_ns > out.start_ns + self.until_ns:
                raise _StopWalk

    def _chunk(self, buf, a: int, b: int) -> None:
        _, _, size, _ = _CHUNK.unpack_from(buf, a)
        if self.skipping and self.channels_from_summary and self._count_unwanted(buf, b, size):
            return  # the chunk record is complete (walk checked its length): its index describes it
        compression, pos = _string(buf, a + _CHUNK.size)
        (length,) = _U64.unpack_from(buf, pos)
        if pos + 8 + length > b:
            return
        data = buf[pos + 8:pos + 8 + length]
        if compression == "zstd" and self.skipping and size > _WHOLE_CHUNK_BYTES:
            self._zstd_chunk(data, size)
            return
        if compression == "zstd":
            try:
                records = self._zstd.decompress(data, max_output_size=size)
            except zstandard.ZstdError:
                return  # a damaged chunk: its messages are lost, the rest still reads
        elif compression == "":
            records = data
        elif compression == "lz4":
            import lz4.frame

            records = lz4.frame.decompress(bytes(data))
        else:
            raise RecordingError(f"{self.out.path}: chunk compression '{compression}' is not supported")
        self.walk(records, 0, len(records), top=False)

    def _count_unwanted(self, buf, at: int, size: int) -> bool:
        """Count a chunk from the message index records at buf[at:] if it holds only topics not kept.

        Returns False (nothing counted) when any of its channels is kept or unknown, or it has no index.
        """
        entries: list[tuple[int, int, TopicCount]] = []
        channels = self.channels
        end = len(buf)
        pos = at
        while pos + _HEAD.size <= end:  # the index records right after the chunk (a plain loop: hot)
            op, record_length = _HEAD.unpack_from(buf, pos)
            a = pos + _HEAD.size
            if op != OP_MESSAGE_INDEX or a + record_length > end:
                break
            pos = a + record_length
            (channel_id,) = _U16.unpack_from(buf, a)
            entry = channels.get(channel_id)
            if entry is None or entry[3]:
                return False
            (length,) = _U32.unpack_from(buf, a + 2)
            for k in range(a + 6, a + 6 + length, _INDEX_ENTRY.size):
                log_ns, offset = _INDEX_ENTRY.unpack_from(buf, k)
                entries.append((offset, log_ns, entry[2]))
        if not entries:
            return False
        entries.sort(key=lambda e: e[0])
        ends = [e[0] for e in entries[1:]] + [size]
        record_overhead = _HEAD.size + _MSG.size
        for (offset, log_ns, counted), end in zip(entries, ends, strict=True):
            self._count(counted, log_ns, end - offset - record_overhead)
        return True

    def _zstd_chunk(self, data, size: int) -> None:
        """Walk a zstd chunk decompressing only as far as its records are needed.

        A live recording's chunk closes after the message that filled it, mostly a camera frame: when
        the chunk's last record is a message of a topic not kept, its header is counted and the rest
        of it is never decompressed (the bulk of a camera-heavy file). Any other record is walked
        exactly as in a fully decompressed chunk.
        """
        stream = _Inflater(self._zstd, data)
        buf = stream.out  # grows in place
        channels = self.channels
        head = _HEAD.size + _MSG.size  # a record's header and, for a message, its own header
        pos = 0
        while pos + _HEAD.size <= size:
            if len(buf) < pos + head:
                stream.upto(min(pos + head, size))
                if len(buf) < pos + _HEAD.size:
                    return  # a damaged chunk: its remaining messages are lost, the rest still reads
            op, length = _HEAD.unpack_from(buf, pos)
            end = pos + _HEAD.size + length
            if end > size:
                return
            if op == OP_MESSAGE and end == size and length >= _MSG.size and len(buf) >= pos + head:
                entry = channels.get(_U16.unpack_from(buf, pos + _HEAD.size)[0])
                if entry is None or not entry[3]:
                    self._message(buf, pos + _HEAD.size, end)
                    return
            if len(buf) < end:
                stream.upto(min(end + head, size))  # this record and the next one's headers
                if len(buf) < end:
                    return
            if op == OP_MESSAGE:
                self._message(buf, pos + _HEAD.size, end)
            else:
                self.walk(buf, pos, end, top=False)
            pos = end

    def _channel(self, buf, a: int) -> None:
        channel_id, schema_id = struct.unpack_from("<HH", buf, a)
        if channel_id in self.channels:
            return
        topic, pos = _string(buf, a + 4)
        encoding, pos = _string(buf, pos)
        counted = self.out.topics.setdefault(topic, TopicCount(topic, self.schema_names.get(schema_id, ""), encoding))
        kept = any(fnmatch.fnmatchcase(topic, p) for p in self.patterns)
        self.channels[channel_id] = (topic, encoding, counted, kept)
        self.skipping = self.skipping or not kept


class _Inflater:
    """A zstd chunk decompressed on demand: ``upto(n)`` decompresses until n bytes are out (or the end).

    zstd decodes whole blocks (up to 128 KiB), so asking for a record header costs at most one block.
    """

    def __init__(self, zstd: zstandard.ZstdDecompressor, data) -> None:
        self._reader = zstd.stream_reader(data, read_across_frames=False)
        self._done = False
        self.out = bytearray()

    def upto(self, n: int) -> None:
        while len(self.out) < n and not self._done:
            try:
                piece = self._reader.read(n - len(self.out))
            except zstandard.ZstdError:
                piece = b""  # damaged: what came out so far is all there is
            if piece:
                self.out += piece
            else:
                self._done = True


def _read_summary_channels(walker: _Walker, buf, size: int) -> bool:
    """Register the schemas and channels of a finished recording's summary; False when it has none."""
    if size < len(MAGIC) * 2 + _FOOTER_SIZE or bytes(buf[size - len(MAGIC):size]) != MAGIC:
        return False
    footer = size - len(MAGIC) - _FOOTER_SIZE
    op, length = _HEAD.unpack_from(buf, footer)
    if op != OP_FOOTER or length != _FOOTER_SIZE - _HEAD.size:
        return False
    (summary_start,) = _U64.unpack_from(buf, footer + _HEAD.size)
    if summary_start == 0 or not len(MAGIC) <= summary_start <= footer:
        return False
    found = False
    for op, a, _ in _records(buf, summary_start, footer):
        if op == OP_SCHEMA:
            (schema_id,) = _U16.unpack_from(buf, a)
            walker.schema_names[schema_id], _ = _string(buf, a + 2)
        elif op == OP_CHANNEL:
            walker._channel(buf, a)
            found = True
    return found


def scan(path: str | Path, keep: Iterable[str] = (), until_s: float | None = None) -> ScannedRecording:
    """Read ``path`` once (finished or cut off), keeping messages of topics matching ``keep``.

    ``until_s`` stops reading at the first message later than that many seconds after the first one
    (counts and duration then cover only what was read).
    """
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such recording")
    if not path.is_file():
        raise RecordingError(f"{path}: not a file (a recording is one .mcap file)")
    out = ScannedRecording(path)
    with open(path, "rb") as f:
        size = path.stat().st_size
        if size < len(MAGIC) or f.read(len(MAGIC)) != MAGIC:
            raise RecordingError(f"{path}: not an MCAP recording (no MCAP magic at the start)")
        # Closed by the garbage collector: slices handed out during the walk may still view it.
        buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    view = memoryview(buf)
    walker = _Walker(out, list(keep), until_s)
    walker.channels_from_summary = _read_summary_channels(walker, view, size)
    try:
        walker.walk(view, len(MAGIC), size, top=True)
    except _StopWalk:
        pass
    return out
