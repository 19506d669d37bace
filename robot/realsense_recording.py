"""Write RGB-D frames into a real librealsense recording (.db3 in librealsense 2.59, .bag before).

A ``software_device`` with a "Stereo Module" (z16 depth) and an "RGB Camera" (rgb8 colour), wrapped in
``rs.recorder``, produces the same file a D455 would: playing it back through ``rs.pipeline`` exercises
the driver's whole path (device from file, depth scale option, alignment, intrinsics) with no camera.
Used by the tests and to turn simulator frames into recordings the robot software can replay.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Iterable

import numpy as np

from common.camera import Intrinsics, RgbdFrame

DEVICE_NAME = "Intel RealSense D455 (software recording)"


class RecordingWriteError(ValueError):
    """Frames that cannot go into one recording (sizes or intrinsics change)."""


def rs_intrinsics(rs, k: Intrinsics):
    """librealsense intrinsics of a pinhole camera (Brown-Conrady, OpenCV coefficient order)."""
    out = rs.intrinsics()
    out.width, out.height = k.width, k.height
    out.fx, out.fy, out.ppx, out.ppy = k.fx, k.fy, k.cx, k.cy
    out.model = rs.distortion.brown_conrady
    out.coeffs = [float(c) for c in (tuple(k.distortion) + (0.0,) * 5)[:5]]
    return out


def _video_stream(rs, kind, fmt, bpp: int, uid: int, k: Intrinsics, fps: int):
    vs = rs.video_stream()
    vs.type, vs.index, vs.uid = kind, 0, uid
    vs.width, vs.height, vs.fps, vs.bpp, vs.fmt = k.width, k.height, fps, bpp, fmt
    vs.intrinsics = rs_intrinsics(rs, k)
    return vs


def write_recording(path: str | Path, frames: Iterable[RgbdFrame], fps: int = 15,
                    depth_scale_m: float = 0.001, serial: str = "000000000000", paced: bool = True) -> int:
    """Record ``frames`` (all of one size and intrinsics) at ``fps``; returns the number written.

    Depth is stored in units of ``depth_scale_m`` (the D455 default is 1 mm), converted from the
    frames' millimetres; the depth_units option of the recorded sensor says which. The recorder
    stamps each frame with its arrival time, and real-time playback follows those stamps, so
    ``paced`` feeds the frames at ``fps`` on the wall clock (unpaced, they would replay as one burst).
    """
    from robot.rs_import import import_pyrealsense2

    rs = import_pyrealsense2()
    frames = list(frames)
    if not frames:
        raise RecordingWriteError("no frames to record")
    k = frames[0].intrinsics
    for f in frames:
        if f.intrinsics != k or f.depth_mm.shape != (k.height, k.width):
            raise RecordingWriteError(f"frame {f.frame_index} differs in size or intrinsics from the first")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()

    device = rs.software_device()
    device.register_info(rs.camera_info.name, DEVICE_NAME)
    device.register_info(rs.camera_info.serial_number, serial)
    depth_sensor = device.add_sensor("Stereo Module")
    colour_sensor = device.add_sensor("RGB Camera")
    depth_profile = depth_sensor.add_video_stream(_video_stream(rs, rs.stream.depth, rs.format.z16, 2, 0, k, fps))
    colour_profile = colour_sensor.add_video_stream(
        _video_stream(rs, rs.stream.color, rs.format.rgb8, 3, 1, k, fps))
    depth_sensor.add_read_only_option(rs.option.depth_units, float(depth_scale_m))
    identity = rs.extrinsics()
    identity.rotation = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    identity.translation = [0.0, 0.0, 0.0]
    depth_profile.register_extrinsics_to(colour_profile, identity)

    recorder = rs.recorder(str(path), device)
    queue = rs.frame_queue(len(frames) * 2 + 2)
    depth_sensor.open(depth_profile)
    colour_sensor.open(colour_profile)
    depth_sensor.start(queue)
    colour_sensor.start(queue)
    scale = 0.001 / depth_scale_m
    t0 = time.monotonic()
    for n, f in enumerate(frames):
        if paced:
            time.sleep(max(0.0, t0 + n / fps - time.monotonic()))
        depth = np.clip(np.rint(f.depth_mm * scale), 0, 65535).astype(np.uint16) if scale != 1.0 else f.depth_mm
        for sensor, profile, pixels, bpp in ((depth_sensor, depth_profile, np.ascontiguousarray(depth), 2),
                                             (colour_sensor, colour_profile, np.ascontiguousarray(f.colour), 3)):
            sw = rs.software_video_frame()
            sw.pixels = pixels
            sw.bpp = bpp
            sw.stride = k.width * bpp
            sw.timestamp = n * 1000.0 / fps
            sw.domain = rs.timestamp_domain.hardware_clock
            sw.frame_number = n
            sw.profile = profile.as_video_stream_profile()
            if bpp == 2:
                sw.depth_units = float(depth_scale_m)
            sensor.on_video_frame(sw)
    for sensor in (depth_sensor, colour_sensor):
        sensor.stop()
        sensor.close()
    recorder.pause()
    del recorder, device  # the file is complete once the recorder and its device are released
    return len(frames)
