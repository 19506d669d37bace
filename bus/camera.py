"""Camera model and the in-memory RGB-D frame every source produces.

One definition of the D455 intrinsics and of a frame, so the simulator, the RealSense driver,
recordings and perception all agree on units: colour is RGB uint8 (H, W, 3), depth is uint16
millimetres (H, W) with 0 meaning "no measurement".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels, plus Brown-Conrady distortion (k1, k2, p1, p2, k3)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def scaled(self, width: int, height: int) -> "Intrinsics":
        """The same lens at another resolution (pixel centres scale with the image)."""
        sx = width / self.width
        sy = height / self.height
        return Intrinsics(
            width=width,
            height=height,
            fx=self.fx * sx,
            fy=self.fy * sy,
            cx=(self.cx + 0.5) * sx - 0.5,
            cy=(self.cy + 0.5) * sy - 0.5,
            distortion=self.distortion,
        )


# The thesis' D455 at 640x480 (SEED.md). Distortion order is OpenCV's (k1, k2, p1, p2, k3).
D455_640x480 = Intrinsics(
    width=640,
    height=480,
    fx=387.045,
    fy=387.045,
    cx=321.626,
    cy=241.316,
    distortion=(-0.05456, 0.06447, -0.00032, -0.00068, -0.02019),
)

DEPTH_MIN_M = 0.4
DEPTH_MAX_M = 10.0


@dataclass
class RgbdFrame:
    """One synchronised colour + depth pair as it arrives from a source.

    ``stamp_ns`` is the source clock's time of capture. ``depth_mm`` is uint16 with 0 = invalid.
    """

    colour: np.ndarray
    depth_mm: np.ndarray
    intrinsics: Intrinsics
    stamp_ns: int
    frame_index: int = 0
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.depth_mm.dtype != np.uint16:
            raise TypeError(f"depth must be uint16 millimetres, got {self.depth_mm.dtype}")
        if self.colour.dtype != np.uint8 or self.colour.ndim != 3:
            raise TypeError("colour must be uint8 (H, W, 3) RGB")

    @property
    def depth_m(self) -> np.ndarray:
        return self.depth_mm.astype(np.float32) * 0.001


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
    if w <= 0 or h <= 0 or len(msg.depth_u16) != w * h * 2 or len(msg.colour_rgb8) != w * h * 3:
        raise BadFrameError(f"camera/rgbd frame {msg.frame_index}: {len(msg.depth_u16)} depth and "
                            f"{len(msg.colour_rgb8)} colour bytes do not fit {w}x{h}")
    if msg.depth_scale_m and abs(msg.depth_scale_m - 0.001) > 1e-12:
        raise BadFrameError(f"depth scale {msg.depth_scale_m} m per unit; only millimetres are supported")
    intrinsics = Intrinsics(w, h, i.fx, i.fy, i.cx, i.cy, tuple(i.distortion) or (0.0,) * 5)
    depth = np.frombuffer(msg.depth_u16, dtype="<u2").reshape(h, w).astype(np.uint16)
    colour = np.frombuffer(msg.colour_rgb8, dtype=np.uint8).reshape(h, w, 3).copy()
    return RgbdFrame(colour, depth, intrinsics, msg.timestamp.ToNanoseconds(), int(msg.frame_index),
                     {"source": msg.source})
