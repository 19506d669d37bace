"""Camera frames survive the bus message and a recording unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from common.camera import D455_640x480, RgbdFrame
from perception.sources import BadFrameError, McapCameraSource, frame_from_msg, frame_to_msg

INTR = D455_640x480.scaled(32, 24)


def make_frame(k: int) -> RgbdFrame:
    rng = np.random.default_rng(k)
    return RgbdFrame(rng.integers(0, 256, (24, 32, 3), dtype=np.uint8),
                     rng.integers(0, 10000, (24, 32), dtype=np.uint16), INTR, 1000 * k, k)


def test_frame_round_trips_through_the_bus_message() -> None:
    frame = make_frame(1)
    back = frame_from_msg(frame_to_msg(frame))
    assert np.array_equal(back.depth_mm, frame.depth_mm) and np.array_equal(back.colour, frame.colour)
    assert back.intrinsics == frame.intrinsics and back.stamp_ns == frame.stamp_ns


def test_truncated_message_is_reported() -> None:
    msg = frame_to_msg(make_frame(2))
    msg.depth_u16 = msg.depth_u16[:-2]
    with pytest.raises(BadFrameError, match="32x24"):
        frame_from_msg(msg)


def test_mcap_source_replays_recorded_frames_in_order(tmp_path) -> None:
    from common.recording import McapRecordingWriter

    path = tmp_path / "frames.mcap"
    with McapRecordingWriter(path) as writer:
        for k in range(3):
            writer.write("camera/rgbd", frame_to_msg(make_frame(k)).SerializeToString(), 1000 * k, 1000 * k, k)
    frames = list(McapCameraSource(path).frames())
    assert [f.frame_index for f in frames] == [0, 1, 2]
    assert np.array_equal(frames[2].depth_mm, make_frame(2).depth_mm)
