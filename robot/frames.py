"""RgbdFrame <-> `camera/rgbd` protobuf, so every camera source publishes the same bytes.

Colour travels as row-major RGB8, depth as little-endian uint16 in units of ``depth_scale_m``
(the bus uses millimetres: 0.001). A frame whose byte counts do not match its intrinsics is refused.
"""

from __future__ import annotations

import numpy as np

from bus.camera import Intrinsics, RgbdFrame
from bus_schemas import sk8o_msgs_pb2 as m

DEPTH_SCALE_M = 0.001


class FrameFormatError(ValueError):
    """A camera/rgbd message whose buffers do not fit its width and height."""


def frame_to_msg(frame: RgbdFrame, source: str) -> m.RgbdFrame:
    """Pack a frame for `camera/rgbd`; ``source`` is "realsense", "sim" or "replay"."""
    k = frame.intrinsics
    h, w = frame.depth_mm.shape
    if frame.colour.shape != (h, w, 3) or (w, h) != (k.width, k.height):
        raise FrameFormatError(f"colour {frame.colour.shape}, depth {frame.depth_mm.shape} and "
                               f"intrinsics {k.width}x{k.height} must describe one image size")
    msg = m.RgbdFrame(
        frame_id="camera_optical",
        intrinsics=m.CameraIntrinsics(width=k.width, height=k.height, fx=k.fx, fy=k.fy, cx=k.cx, cy=k.cy,
                                      distortion=list(k.distortion)),
        colour_rgb8=np.ascontiguousarray(frame.colour).tobytes(),
        depth_u16=np.ascontiguousarray(frame.depth_mm, dtype="<u2").tobytes(),
        depth_scale_m=DEPTH_SCALE_M,
        frame_index=int(frame.frame_index),
        source=source,
    )
    msg.timestamp.FromNanoseconds(int(frame.stamp_ns))
    return msg


def msg_to_frame(msg: m.RgbdFrame) -> RgbdFrame:
    """Unpack `camera/rgbd`; depth in another scale is converted to millimetres."""
    k = msg.intrinsics
    w, h = int(k.width), int(k.height)
    if len(msg.colour_rgb8) != w * h * 3 or len(msg.depth_u16) != w * h * 2:
        raise FrameFormatError(f"camera/rgbd {w}x{h} needs {w * h * 3} colour and {w * h * 2} depth bytes, "
                               f"got {len(msg.colour_rgb8)} and {len(msg.depth_u16)}")
    colour = np.frombuffer(msg.colour_rgb8, np.uint8).reshape(h, w, 3)
    depth = np.frombuffer(msg.depth_u16, "<u2").reshape(h, w).astype(np.uint16)
    scale = msg.depth_scale_m or DEPTH_SCALE_M
    if not np.isclose(scale, DEPTH_SCALE_M):
        depth_mm = np.rint(depth * (scale / DEPTH_SCALE_M))
        depth = np.clip(depth_mm, 0, np.iinfo(np.uint16).max).astype(np.uint16)
    intrinsics = Intrinsics(width=w, height=h, fx=k.fx, fy=k.fy, cx=k.cx, cy=k.cy,
                            distortion=tuple(k.distortion) or (0.0,) * 5)
    return RgbdFrame(colour=colour, depth_mm=depth, intrinsics=intrinsics,
                     stamp_ns=msg.timestamp.ToNanoseconds(), frame_index=int(msg.frame_index),
                     meta={"source": msg.source})
