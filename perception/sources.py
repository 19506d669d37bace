"""Camera sources behind one interface: ``frames()`` yields :class:`bus.camera.RgbdFrame`.

This module has the conversion between the in-memory frame and the ``camera/rgbd`` bus message
(sk8o.RgbdFrame) and the recorded-MCAP source. The live bus source (a ``camera/rgbd`` reader of
one) and the RealSense source come with the perception node and the robot issue.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterator, Protocol

import numpy as np

from bus.camera import Intrinsics, RgbdFrame

CAMERA_TOPIC = "camera/rgbd"


class CameraSource(Protocol):
    def frames(self) -> Iterator[RgbdFrame]:
        """Frames in capture order until the source ends."""


class BadFrameError(ValueError):
    """A camera/rgbd message whose buffers do not match its intrinsics."""


def frame_to_msg(frame: RgbdFrame, source: str = "sim", frame_id: str = "camera"):
    """sk8o.RgbdFrame message of one frame (depth in millimetres)."""
    from bus_schemas import sk8o_msgs_pb2 as m

    intr = frame.intrinsics
    msg = m.RgbdFrame()
    msg.timestamp.FromNanoseconds(int(frame.stamp_ns))
    msg.frame_id = frame_id
    msg.intrinsics.width, msg.intrinsics.height = intr.width, intr.height
    msg.intrinsics.fx, msg.intrinsics.fy, msg.intrinsics.cx, msg.intrinsics.cy = intr.fx, intr.fy, intr.cx, intr.cy
    msg.intrinsics.distortion.extend(intr.distortion)
    msg.colour_rgb8 = np.ascontiguousarray(frame.colour).tobytes()
    msg.depth_u16 = np.ascontiguousarray(frame.depth_mm, dtype="<u2").tobytes()
    msg.depth_scale_m = 0.001
    msg.frame_index = int(frame.frame_index)
    msg.source = source
    return msg


def frame_from_msg(msg) -> RgbdFrame:
    """Inverse of :func:`frame_to_msg`; :class:`BadFrameError` when the sizes disagree."""
    i = msg.intrinsics
    w, h = int(i.width), int(i.height)
    if len(msg.depth_u16) != w * h * 2 or len(msg.colour_rgb8) != w * h * 3:
        raise BadFrameError(f"camera/rgbd frame {msg.frame_index}: {len(msg.depth_u16)} depth and "
                            f"{len(msg.colour_rgb8)} colour bytes do not fit {w}x{h}")
    if msg.depth_scale_m and abs(msg.depth_scale_m - 0.001) > 1e-12:
        raise BadFrameError(f"depth scale {msg.depth_scale_m} m per unit; only millimetres are supported")
    intrinsics = Intrinsics(w, h, i.fx, i.fy, i.cx, i.cy, tuple(i.distortion) or (0.0,) * 5)
    depth = np.frombuffer(msg.depth_u16, dtype="<u2").reshape(h, w).astype(np.uint16)
    colour = np.frombuffer(msg.colour_rgb8, dtype=np.uint8).reshape(h, w, 3).copy()
    return RgbdFrame(colour, depth, intrinsics, msg.timestamp.ToNanoseconds(), int(msg.frame_index),
                     {"source": msg.source})


class McapCameraSource:
    """Frames of a recorded MCAP file's ``camera/rgbd`` channel, in file order."""

    def __init__(self, path: str | Path, topic: str = CAMERA_TOPIC) -> None:
        self.path = Path(path)
        self.topic = topic

    def frames(self) -> Iterator[RgbdFrame]:
        from bus.recording import read_messages

        for record in read_messages(self.path, topics=[self.topic]):
            yield frame_from_msg(record.decode())
