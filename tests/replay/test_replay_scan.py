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
    """A recording like a live one: small messages, then a camera frame that fills and closes the chunk."""
    import random

    from common.recording import McapRecordingWriter

    rng = random.Random(7)
    with McapRecordingWriter(path, metadata={"mission": "m.yaml"}) as w:
        for i in range(frames):
            t = (i + 1) * 66_000_000
            w.write("slam/tracking", b"\x08\x01" + bytes([i]), t, t, i + 1)
            w.write("executive/tree", b"\x10" + bytes([i + 1]), t + 1, t + 1, i + 1)
            w.write("camera/rgbd", rng.randbytes(frame_bytes // 2) + bytes(frame_bytes // 2), t + 2, t + 2, i + 1)
    return path


def test_frames_closing_chunks_are_counted_without_decompressing_them(tmp_path, monkeypatch):
    """The frame that ends a chunk is counted from its header; what is kept and counted is unchanged."""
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
