"""The recording written on its own thread holds what a direct writer holds, in the same order, and a
failure on that thread reaches the caller instead of vanishing."""

from __future__ import annotations

import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from common.foxglove_channels import FoxgloveChannels
from common.recording import McapRecordingWriter, read_messages
from common.recording_thread import BackgroundWriter


def _messages(count: int) -> list[tuple[str, bytes, int]]:
    out = []
    for k in range(count):
        cmd = m.MotorCommand(speed_mps=0.01 * k, yaw_rate_rps=-0.02 * k)
        cmd.timestamp.FromNanoseconds(k * 1_000_000)
        out.append(("cmd/motors", cmd.SerializeToString(), k * 1_000_000))
        status = m.TrackingStatus(state=m.TrackingStatus.OK, reason=f"frame {k}")
        out.append(("slam/tracking", status.SerializeToString(), k * 1_000_000 + 1))
    return out


def _contents(path) -> list[tuple[str, bytes, int, int]]:
    return [(r.topic, r.data, r.log_time_ns, r.seq) for r in read_messages(path)]


def test_the_background_file_is_the_direct_file(tmp_path):
    direct = McapRecordingWriter(tmp_path / "direct.mcap", foxglove=FoxgloveChannels())
    queued = BackgroundWriter(McapRecordingWriter(tmp_path / "queued.mcap", foxglove=FoxgloveChannels()))
    for seq, (topic, data, t) in enumerate(_messages(700)):  # more than the queue holds at once
        direct.write(topic, data, t, t, seq)
        queued.write(topic, data, t, t, seq)
    direct.finish()
    queued.finish()
    want = _contents(tmp_path / "direct.mcap")
    assert len(want) >= 1400  # the Foxglove channels come along
    assert _contents(tmp_path / "queued.mcap") == want


def test_a_failure_on_the_writer_thread_reaches_the_caller(tmp_path):
    queued = BackgroundWriter(McapRecordingWriter(tmp_path / "bad.mcap"))
    queued.write("no/such/topic", b"", 0, 0, 0)  # the registry refuses it on the worker
    with pytest.raises(KeyError, match="no/such/topic"):
        queued.finish()


def test_drain_waits_for_everything_handed_over(tmp_path):
    queued = BackgroundWriter(McapRecordingWriter(tmp_path / "drained.mcap"))
    for seq, (topic, data, t) in enumerate(_messages(300)):
        queued.write(topic, data, t, t, seq)
    queued.drain()
    assert queued.writer.messages == 600
    queued.finish()
