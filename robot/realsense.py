"""The D455 as a camera source: 640x480 depth + colour at 15 Hz, depth aligned to colour, on `camera/rgbd`.

``RealSenseSource`` opens either the connected camera or a librealsense recording (.db3, or .bag where
the library still reads it) through the same ``rs.pipeline`` path, and yields
:class:`common.camera.RgbdFrame` with the colour stream's intrinsics as the device reports them and
depth converted to millimetres with the device's depth scale.

``RealSenseNode`` publishes those frames. When frames stop arriving it marks the camera lost: it
publishes nothing (so the pose goes stale and the SLAM guard stops the robot), logs once, counts the
outage in its stats, and logs again when frames come back.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Iterator

import numpy as np

from bus.node import Bus, Node
from common.camera import Intrinsics, RgbdFrame, frame_to_msg
from common.clock import Clock

log = logging.getLogger("sk8o.robot.realsense")

DEPTH_MM_M = 0.001


class RealSenseError(RuntimeError):
    """The camera cannot deliver the frames sk8o needs."""


class NoCameraError(RealSenseError):
    """No RealSense device is connected (or the recording file is missing)."""


class UsbLinkError(RealSenseError):
    """The camera is on a USB 2 link; 640x480 depth + colour at 15 Hz needs USB 3."""


class CameraLostError(RealSenseError):
    """No frameset arrived within the timeout."""


@dataclass(frozen=True)
class RealSenseSettings:
    """What to open. ``recording`` set: play that file instead of a camera (``realtime`` paces it)."""

    width: int = 640
    height: int = 480
    fps: int = 15
    serial: str | None = None
    recording: Path | None = None
    realtime: bool = True
    repeat: bool = False
    timeout_s: float = 1.0
    require_usb3: bool = True

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0 or self.fps <= 0:
            raise RealSenseError(f"camera mode {self.width}x{self.height} at {self.fps} Hz is not a mode")
        if not self.timeout_s > 0:
            raise RealSenseError(f"timeout_s must be > 0, got {self.timeout_s}")


def check_usb_link(descriptor: str, serial: str = "") -> None:
    """Refuse a USB 2.x link; ``descriptor`` is librealsense's usb_type_descriptor ("3.2", "2.1")."""
    if descriptor.strip().startswith("2"):
        raise UsbLinkError(
            f"RealSense {serial} is connected over USB {descriptor}: 640x480 depth + colour at 15 Hz needs "
            "USB 3. Use a USB 3 port (blue) and a USB 3 capable USB-C cable, then replug the camera.")


def intrinsics_from_rs(i) -> Intrinsics:
    """bus Intrinsics from librealsense's (Brown-Conrady coefficients are OpenCV's k1, k2, p1, p2, k3)."""
    return Intrinsics(width=int(i.width), height=int(i.height), fx=float(i.fx), fy=float(i.fy),
                      cx=float(i.ppx), cy=float(i.ppy), distortion=tuple(float(c) for c in i.coeffs))


def depth_to_mm(depth: np.ndarray, depth_scale_m: float) -> np.ndarray:
    """Device depth units -> uint16 millimetres (0 stays 0 = invalid)."""
    if abs(depth_scale_m - DEPTH_MM_M) < 1e-9:
        return np.ascontiguousarray(depth, dtype=np.uint16)
    mm = np.rint(depth.astype(np.float32) * (depth_scale_m / DEPTH_MM_M))
    return np.clip(mm, 0, 65535).astype(np.uint16)


class RealSenseSource:
    """Aligned RGB-D framesets from a D455 or a recording, through ``rs.pipeline``."""

    def __init__(self, settings: RealSenseSettings | None = None, clock: Clock | None = None) -> None:
        from common.clock import WallClock

        self.settings = settings or RealSenseSettings()
        self.clock = clock or WallClock()
        self._rs: ModuleType | None = None  # pyrealsense2, once start() has imported it
        self._pipeline = None
        self._align = None
        self.depth_scale_m = DEPTH_MM_M
        self.intrinsics: Intrinsics | None = None
        self.device_name = ""
        self.count = 0

    # --- opening --------------------------------------------------------------------------
    def start(self) -> "RealSenseSource":
        try:
            from robot.rs_import import import_pyrealsense2

            rs = import_pyrealsense2()
        except ImportError as exc:
            raise RealSenseError(f"pyrealsense2 is not usable ({exc}); install the robot extra: "
                                 "python3 -m pip install -e '.[robot]'") from exc
        self._rs = rs
        s = self.settings
        config = rs.config()
        if s.recording is not None:
            if not Path(s.recording).is_file():
                raise NoCameraError(f"RealSense recording {s.recording} does not exist")
            config.enable_device_from_file(str(s.recording), repeat_playback=s.repeat)
        else:
            serial = self._pick_camera(rs)
            config.enable_device(serial)
            config.enable_stream(rs.stream.depth, s.width, s.height, rs.format.z16, s.fps)
            config.enable_stream(rs.stream.color, s.width, s.height, rs.format.rgb8, s.fps)
        pipeline = rs.pipeline()
        try:
            profile = pipeline.start(config)
        except RuntimeError as exc:
            what = f"recording {s.recording}" if s.recording else f"{s.width}x{s.height} at {s.fps} Hz"
            raise RealSenseError(f"RealSense cannot start {what}: {exc}") from exc
        device = profile.get_device()
        if s.recording is not None:
            device.as_playback().set_real_time(s.realtime)
        self.device_name = device.get_info(rs.camera_info.name)
        self.depth_scale_m = float(device.first_depth_sensor().get_depth_scale())
        colour = profile.get_stream(rs.stream.color).as_video_stream_profile()
        self.intrinsics = intrinsics_from_rs(colour.get_intrinsics())
        self._align = rs.align(rs.stream.color)
        self._pipeline = pipeline
        log.info("RealSense %s: %dx%d, depth scale %.6f m", self.device_name, self.intrinsics.width,
                 self.intrinsics.height, self.depth_scale_m)
        return self

    def _pick_camera(self, rs) -> str:
        devices = list(rs.context().query_devices())
        if not devices:
            raise NoCameraError("no RealSense camera is connected: plug the D455 into a USB 3 port "
                                "(check with rs-enumerate-devices or lsusb | grep 8086)")
        found = {d.get_info(rs.camera_info.serial_number): d for d in devices}
        serial = self.settings.serial or next(iter(found))
        if serial not in found:
            raise NoCameraError(f"no RealSense with serial {serial}; connected: {', '.join(found)}")
        dev = found[serial]
        if self.settings.require_usb3 and dev.supports(rs.camera_info.usb_type_descriptor):
            check_usb_link(dev.get_info(rs.camera_info.usb_type_descriptor), serial)
        return serial

    # --- reading --------------------------------------------------------------------------
    def read(self) -> RgbdFrame:
        """The next aligned frame; :class:`CameraLostError` when none arrives within the timeout."""
        if self._pipeline is None:
            raise RealSenseError("RealSenseSource.read() before start()")
        # A frameset with only one of the two streams (start-up, a dropped frame) is skipped.
        deadline_ns = time.monotonic_ns() + int(self.settings.timeout_s * 1e9)
        while True:
            wait_ms = max(1, (deadline_ns - time.monotonic_ns()) // 1_000_000)
            ok, frameset = self._pipeline.try_wait_for_frames(int(wait_ms))
            if not ok:
                raise CameraLostError(f"no frames from the RealSense for {self.settings.timeout_s:.1f} s")
            if frameset.get_depth_frame() and frameset.get_color_frame():
                break
            if time.monotonic_ns() >= deadline_ns:
                raise CameraLostError(f"no frameset with both depth and colour for {self.settings.timeout_s:.1f} s")
        aligned = self._align.process(frameset)
        depth, colour = aligned.get_depth_frame(), aligned.get_color_frame()
        # Copies: no numpy array may keep a librealsense frame (and its pool) alive past read().
        colour_rgb = np.array(colour.get_data(), dtype=np.uint8, copy=True)
        if colour.get_profile().format() == self._rs.format.bgr8:
            colour_rgb = np.ascontiguousarray(colour_rgb[..., ::-1])
        depth_raw = np.array(depth.get_data(), dtype=np.uint16, copy=True)
        frame = RgbdFrame(colour=colour_rgb, depth_mm=depth_to_mm(depth_raw, self.depth_scale_m),
                          intrinsics=self.intrinsics, stamp_ns=self.clock.now_ns(), frame_index=self.count,
                          meta={"device_frame": int(colour.get_frame_number()),
                                "device_time_ms": float(colour.get_timestamp())})
        self.count += 1
        return frame

    def playback_finished(self) -> bool:
        """True once a (non-repeating) recording has played to its end."""
        if self._pipeline is None or self.settings.recording is None:
            return False
        playback = self._pipeline.get_active_profile().get_device().as_playback()
        return playback.current_status() == self._rs.playback_status.stopped

    def frames(self) -> Iterator[RgbdFrame]:
        """Frames until a recording ends (a live camera raises CameraLostError instead)."""
        while True:
            try:
                yield self.read()
            except CameraLostError:
                if self.playback_finished():
                    return
                raise

    def stop(self) -> None:
        if self._pipeline is not None:
            try:
                self._pipeline.stop()
            except RuntimeError:
                pass
            self._pipeline = None

    def __enter__(self) -> "RealSenseSource":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


class RealSenseNode(Node):
    """Publishes `camera/rgbd` from a :class:`RealSenseSource` on a thread of its own."""

    def __init__(self, bus: Bus | None = None, clock: Clock | None = None, *,
                 settings: RealSenseSettings | None = None, source: RealSenseSource | None = None,
                 name: str = "realsense") -> None:
        super().__init__(name, bus, clock)
        try:
            self.source = source or RealSenseSource(settings, self.clock).start()
        except Exception:
            super().close()  # no camera: leave no token or session behind
            raise
        self.publisher("camera/rgbd")
        self.lost = False
        self.lost_event = threading.Event()  # set while the camera is lost (tests, status)
        self.outages = 0
        self.finished = threading.Event()
        th = threading.Thread(target=self._loop, name=f"{name}:frames", daemon=True)
        self._threads.append(th)
        th.start()

    def _loop(self) -> None:
        while not self.stop_event.is_set():
            try:
                frame = self.source.read()
            except CameraLostError as exc:
                if self.source.playback_finished():
                    log.warning("%s: recording ended after %d frames", self.name, self.source.count)
                    self.finished.set()
                    return
                if not self.lost:
                    self.lost = True
                    self.lost_event.set()
                    self.outages += 1
                    self._stats["camera"].callback_errors += 1
                    log.error("%s: camera lost: %s; publishing nothing until frames return", self.name, exc)
                continue
            except RuntimeError as exc:  # librealsense errors mid-stream (unplugged camera)
                self._stats["camera"].callback_errors += 1
                self._report("camera", f"{type(exc).__name__}: {exc}")
                continue
            if self.lost:
                self.lost = False
                self.lost_event.clear()
                log.warning("%s: camera back after an outage", self.name)
            self.publish("camera/rgbd", frame_to_msg(frame, "realsense"), stamp_ns=frame.stamp_ns)

    def close(self) -> None:
        self.stop_event.set()
        for th in self._threads:
            th.join(timeout=self.source.settings.timeout_s + 1.0)
        self.source.stop()
        super().close()


def run(bus: Bus | None = None, clock: Clock | None = None, **settings) -> None:
    """`sk8o realsense`: publish the camera until SIGINT/SIGTERM."""
    RealSenseNode(bus, clock, settings=RealSenseSettings(**settings)).spin()
