"""Camera model and the in-memory RGB-D frame every source produces.

One definition of the D455 intrinsics and of a frame, so the simulator, the RealSense driver,
recordings and perception all agree on units: colour is RGB uint8 (H, W, 3), depth is uint16
millimetres (H, W) with 0 meaning "no measurement".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from bus_schemas import sk8o_msgs_pb2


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


# D455 stereo depth noise: sigma = k * z^2, 2 % at 4 m (mapping's ray margins, SLAM's point fusion).
D455_DEPTH_SIGMA_PER_M2 = 0.005

# The thesis' D455 at 640x480. Distortion order is OpenCV's (k1, k2, p1, p2, k3).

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
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.depth_mm.dtype != np.uint16:
            raise TypeError(f"depth must be uint16 millimetres, got {self.depth_mm.dtype}")
        if self.colour.dtype != np.uint8 or self.colour.ndim != 3:
            raise TypeError("colour must be uint8 (H, W, 3) RGB")

    @property
    def depth_m(self) -> np.ndarray:
        return self.depth_mm.astype(np.float32) * 0.001


class BadFrameError(ValueError):
    """A frame or camera/rgbd message whose buffers do not fit its width and height."""


DEPTH_SCALE_M = 0.001  # the bus carries depth in millimetres


def frame_to_msg(frame: RgbdFrame, source: str = "sim", frame_id: str = "camera") -> sk8o_msgs_pb2.RgbdFrame:
    """Pack a frame for `camera/rgbd`; ``source`` is "realsense", "sim" or "replay"."""
    from bus_schemas import sk8o_msgs_pb2 as m

    k = frame.intrinsics
    h, w = frame.depth_mm.shape
    if frame.colour.shape != (h, w, 3) or (w, h) != (k.width, k.height):
        raise BadFrameError(f"colour {frame.colour.shape}, depth {frame.depth_mm.shape} and "
                            f"intrinsics {k.width}x{k.height} must describe one image size")
    msg = m.RgbdFrame(
        frame_id=frame_id,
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


def frame_from_msg(msg: sk8o_msgs_pb2.RgbdFrame) -> RgbdFrame:
    """Unpack `camera/rgbd`; depth in another scale is converted to millimetres."""
    k = msg.intrinsics
    w, h = int(k.width), int(k.height)
    if w <= 0 or h <= 0 or len(msg.colour_rgb8) != w * h * 3 or len(msg.depth_u16) != w * h * 2:
        raise BadFrameError(f"camera/rgbd frame {msg.frame_index} {w}x{h} needs {w * h * 3} colour and "
                            f"{w * h * 2} depth bytes, got {len(msg.colour_rgb8)} and {len(msg.depth_u16)}")
    colour = np.frombuffer(msg.colour_rgb8, np.uint8).reshape(h, w, 3).copy()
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
