"""The selective recording scan reads what the mcap package reads, finished or cut off."""

from __future__ import annotations

from common.recording import read_messages
from debug.scan import scan


def as_tuples(messages):
    return [(r.topic, r.seq, r.log_time_ns, r.publish_time_ns, r.data, r.schema_name) for r in messages]


def test_scan_keeps_the_same_messages_as_the_mcap_reader(mission_recording):
    rec = scan(mission_recording, ["executive/*", "slam/*"])
    expected = list(read_messages(mission_recording, ["executive/*", "slam/*"]))
    assert as_tuples(rec.messages) == as_tuples(expected)
    everything = list(read_messages(mission_recording))
    counts = {}
    for r in everything:
        counts[r.topic] = counts.get(r.topic, 0) + 1
    assert {t: c.count for t, c in rec.topics.items()} == counts
    assert rec.sk8o_metadata["mission"].endswith("reach_goal.yaml")
    assert (rec.start_ns, rec.end_ns) == (everything[0].log_time_ns, everything[-1].log_time_ns)


def test_scan_of_a_file_cut_anywhere_returns_a_prefix_of_the_messages(mission_recording, tmp_path):
    data = mission_recording.read_bytes()
    full = as_tuples(scan(mission_recording, ["*"]).messages)
    for fraction in (0.13, 0.5, 0.77):  # the data section (the summary section after it holds no messages)
        cut = tmp_path / f"cut_{fraction}.mcap"
        cut.write_bytes(data[: int(len(data) * fraction)])
        got = as_tuples(scan(cut, ["*"]).messages)
        assert got == full[: len(got)]
        assert len(got) < len(full)


def test_scan_until_stops_after_the_asked_time(mission_recording):
    rec = scan(mission_recording, ["executive/tree"], until_s=5.0)
    assert rec.messages and all(rec.rel_s(r.log_time_ns) <= 5.0 for r in rec.messages)
    assert rec.duration_s < 5.2


def test_a_recording_with_lz4_chunks_scans_like_the_mcap_reader(tmp_path):
    """Other tools write lz4 chunks (the mcap CLI's default): the scan must read them, not crash."""
    from mcap.writer import CompressionType, Writer

    path = tmp_path / "lz4.mcap"
    with open(path, "wb") as f:
        writer = Writer(f, compression=CompressionType.LZ4, chunk_size=256)
        writer.start()
        schema = writer.register_schema("raw", "jsonschema", b"{}")
        channel = writer.register_channel("log", "json", schema)
        for i in range(50):
            writer.add_message(channel, log_time=i * 1000, publish_time=i * 1000, data=b'{"i": %d}' % i,
                               sequence=i)
        writer.finish()
    rec = scan(path, ["log"])
    assert [r.data for r in rec.messages] == [b'{"i": %d}' % i for i in range(50)]


def _frames_closing_chunks(path, frames=12, frame_bytes=300_000):
    """A recording as live ones were written before large messages got chunks of their own: small
    messages, then a camera frame that fills and closes the chunk (written with mcap's own Writer)."""
    import random

    from mcap.writer import CompressionType, Writer
    from mcap_protobuf.schema import build_file_descriptor_set

    from bus_schemas.registry import TOPICS

    rng = random.Random(7)
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=64 * 1024, compression=CompressionType.ZSTD)
        writer.start(profile="sk8o", library="sk8o")
        writer.add_metadata("sk8o", {"mission": "m.yaml"})
        channels = {}
        for topic in ("slam/tracking", "executive/tree", "camera/rgbd"):
            message_type = TOPICS[topic].message_type
            schema = writer.register_schema(message_type.DESCRIPTOR.full_name, "protobuf",
                                            build_file_descriptor_set(message_type).SerializeToString())
            channels[topic] = writer.register_channel(topic, "protobuf", schema)
        for i in range(frames):
            t = (i + 1) * 66_000_000
            for k, (topic, data) in enumerate((
                    ("slam/tracking", b"\x08\x01" + bytes([i])), ("executive/tree", b"\x10" + bytes([i + 1])),
                    ("camera/rgbd", rng.randbytes(frame_bytes // 2) + bytes(frame_bytes // 2)))):
                writer.add_message(channels[topic], log_time=t + k, data=data, publish_time=t + k, sequence=i + 1)
        writer.finish()
    return path


def test_frames_closing_chunks_are_counted_without_decompressing_them(tmp_path, monkeypatch):
    """In an older recording the frame that ends a chunk is counted from its header; what is kept and
    counted is unchanged."""
    import debug.scan as scan_module

    path = _frames_closing_chunks(tmp_path / "frames.mcap")
    inflaters = []
    real_init = scan_module._Inflater.__init__

    def recording_init(self, zstd, data):
        real_init(self, zstd, data)
        inflaters.append(self)

    monkeypatch.setattr(scan_module._Inflater, "__init__", recording_init)
    rec = scan(path, ["slam/*", "executive/*"])
    expected = list(read_messages(path, ["slam/*", "executive/*"]))
    assert as_tuples(rec.messages) == as_tuples(expected)
    everything = list(read_messages(path))
    assert rec.topics["camera/rgbd"].count == 12
    assert rec.topics["camera/rgbd"].bytes == sum(len(r.data) for r in everything if r.topic == "camera/rgbd")
    assert (rec.start_ns, rec.end_ns) == (everything[0].log_time_ns, everything[-1].log_time_ns)
    assert inflaters, "the zstd chunks were read on demand"
    decompressed = sum(len(i.out) for i in inflaters)
    assert decompressed < 0.5 * 12 * 300_000  # most of every frame was never decompressed
    # Keeping the frames too reads every byte, as the full decompression does.
    full = scan(path, ["*"])
    assert as_tuples(full.messages) == as_tuples(everything)


def _live_like_recording(path, frames=12, frame_bytes=300_000):
    """Written by sk8o's writer: small messages every tick, a large frame every tick, and a large
    grid on a channel that first appears half way through."""
    import random

    from common.recording import McapRecordingWriter

    rng = random.Random(11)
    with McapRecordingWriter(path, metadata={"mission": "m.yaml"}) as w:
        for i in range(frames):
            t = (i + 1) * 66_000_000
            w.write("slam/tracking", b"\x08\x01" + bytes([i]), t, t, i + 1)
            w.write("camera/rgbd", rng.randbytes(frame_bytes // 2) + bytes(frame_bytes // 2), t + 1, t + 1, i + 1)
            w.write("executive/tree", b"\x10" + bytes([i + 1]), t + 2, t + 2, i + 1)
            if i >= frames // 2:
                w.write("map/grid", rng.randbytes(40_000), t + 3, t + 3, i + 1)
    return path


def _chunk_topics(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return [sorted(summary.channels[c].topic for c in index.message_index_offsets)
            for index in summary.chunk_indexes], summary


def test_a_large_message_gets_a_chunk_of_its_own(tmp_path):
    path = _live_like_recording(tmp_path / "live.mcap")
    chunks, _ = _chunk_topics(path)
    assert chunks.count(["camera/rgbd"]) == 12
    assert chunks.count(["map/grid"]) == 6
    assert all(len(topics) == 1 for topics in chunks if {"camera/rgbd", "map/grid"} & set(topics))
    assert as_tuples(scan(path, ["*"]).messages) == as_tuples(read_messages(path))


def _damage_chunks_of(path, topic):
    """Overwrite the compressed data of every chunk holding ``topic``: only its index can count it."""
    _, summary = _chunk_topics(path)
    data = bytearray(path.read_bytes())
    damaged = 0
    for index in summary.chunk_indexes:
        if {summary.channels[c].topic for c in index.message_index_offsets} == {topic}:
            start = index.chunk_start_offset + index.chunk_length - index.compressed_size
            data[start:start + 64] = bytes(64)  # the zstd frame header and the first block's start
            damaged += 1
    path.write_bytes(bytes(data))
    return damaged


def test_a_finished_recording_counts_unwanted_chunks_from_their_index_without_decompressing(tmp_path):
    path = _live_like_recording(tmp_path / "live.mcap")
    wanted = ["slam/*", "executive/*", "map/*"]
    expected = as_tuples(read_messages(path, wanted))
    frames = [r for r in read_messages(path) if r.topic == "camera/rgbd"]
    assert _damage_chunks_of(path, "camera/rgbd") == 12
    rec = scan(path, wanted)
    assert as_tuples(rec.messages) == expected
    camera = rec.topics["camera/rgbd"]
    assert camera.count == 12
    assert camera.bytes == sum(len(r.data) for r in frames)
    assert (camera.first_ns, camera.last_ns) == (frames[0].log_time_ns, frames[-1].log_time_ns)


def test_a_cut_off_recording_of_the_new_layout_keeps_every_wanted_message(tmp_path):
    """Without a summary, chunks are read as before (a chunk may carry another channel's record)."""
    path = _live_like_recording(tmp_path / "live.mcap")
    full = as_tuples(read_messages(path))
    data = path.read_bytes()
    for fraction in (0.3, 0.6, 0.9):
        cut = tmp_path / f"cut_{fraction}.mcap"
        cut.write_bytes(data[: int(len(data) * fraction)])
        got = scan(cut, ["map/*", "executive/*"])
        kept = [m for m in full if m[0].startswith(("map/", "executive/"))]
        assert as_tuples(got.messages) == kept[: len(got.messages)]
        everything = as_tuples(scan(cut, ["*"]).messages)
        assert everything == full[: len(everything)]
        assert got.topics["camera/rgbd"].count == sum(1 for m in everything if m[0] == "camera/rgbd")
