"""RealSense source through librealsense itself: sim frames -> .db3 recording -> rs.pipeline -> camera/rgbd."""

from __future__ import annotations

import threading

import numpy as np
import pytest

try:  # CI must run these: a missing library is an error with its fix, not a skip
    from robot.rs_import import import_pyrealsense2

    import_pyrealsense2()
except ImportError as exc:
    raise ImportError(f"pyrealsense2 does not load ({exc}): pip install -e '.[robot]'") from exc

from bus import Node
from common.camera import D455_640x480
from common.camera import frame_from_msg as msg_to_frame
from robot.realsense import (
    CameraLostError,
    NoCameraError,
    RealSenseNode,
    RealSenseSettings,
    RealSenseSource,
    UsbLinkError,
    check_usb_link,
    depth_to_mm,
)
from robot.realsense_recording import write_recording
from sim.render import Renderer
from sim.render_view import camera_pose_at
from sim.world import load_world

SMALL = D455_640x480.scaled(160, 120)


@pytest.fixture(scope="module")
def sim_frames():
    renderer = Renderer(load_world("lab"), SMALL, seed=5)
    x, y, yaw = renderer.world.start_pose
    return [renderer.render(camera_pose_at(x + 0.05 * i, y, yaw + 0.1 * i), stamp_ns=i) for i in range(6)]


@pytest.fixture(scope="module")
def recording(tmp_path_factory, sim_frames):
    path = tmp_path_factory.mktemp("rs") / "sim.db3"
    write_recording(path, sim_frames, fps=15)
    return path


def test_recording_plays_back_with_the_recorded_intrinsics_and_depth_scale(recording, sim_frames):
    # Not real time: playback waits for the reader, so a loaded machine drops nothing but what the
    # pipeline's syncer may drop while it starts.
    settings = RealSenseSettings(width=SMALL.width, height=SMALL.height, recording=recording, realtime=False,
                                 timeout_s=0.3)
    with RealSenseSource(settings) as source:
        frames = list(source.frames())
        assert source.depth_scale_m == pytest.approx(0.001, rel=1e-6)
    played = [f.meta["device_frame"] for f in frames]
    assert played == sorted(set(played)) and played[-1] == len(sim_frames) - 1
    assert len(played) >= 2
    k = frames[0].intrinsics
    assert (k.width, k.height) == (SMALL.width, SMALL.height)
    assert (k.fx, k.fy, k.cx, k.cy) == pytest.approx((SMALL.fx, SMALL.fy, SMALL.cx, SMALL.cy), rel=1e-6)
    for f in frames:
        original = sim_frames[f.meta["device_frame"]]
        assert np.array_equal(f.colour, original.colour)
        valid = (original.depth_mm > 0) & (f.depth_mm > 0)
        # Aligned to an identical colour camera: the same depth where both are valid, except
        # where the reprojection rounds a pixel across a depth edge.
        assert valid.mean() > 0.5
        same = np.abs(f.depth_mm[valid].astype(int) - original.depth_mm[valid]) <= 1
        assert same.mean() > 0.95


def test_depth_in_other_units_arrives_in_millimetres(tmp_path, sim_frames):
    path = tmp_path / "coarse.db3"
    write_recording(path, sim_frames, depth_scale_m=0.002)
    settings = RealSenseSettings(recording=path, realtime=False, timeout_s=0.3)
    with RealSenseSource(settings) as source:
        frame = next(source.frames())
        assert source.depth_scale_m == pytest.approx(0.002, rel=1e-6)
    original = sim_frames[frame.meta["device_frame"]].depth_mm
    valid = (original > 0) & (frame.depth_mm > 0)
    assert (np.abs(frame.depth_mm[valid].astype(int) - original[valid]) <= 1).mean() > 0.95


def test_recording_reaches_camera_rgbd_on_the_bus(bus_pair, recording):
    listener_bus, node_bus = bus_pair
    listener = Node("listener", listener_bus)
    got, first = [], threading.Event()

    def on_frame(r):
        got.append(r)
        first.set()

    listener.subscribe("camera/rgbd", on_frame)
    settings = RealSenseSettings(recording=recording, realtime=True, timeout_s=0.3)
    node = RealSenseNode(node_bus, settings=settings)
    try:
        assert first.wait(10.0), "no camera/rgbd frame arrived"
        assert node.finished.wait(10.0)
    finally:
        node.close()
        listener.close()
    frame = msg_to_frame(got[0].msg)
    assert got[0].msg.source == "realsense"
    assert got[0].msg.depth_scale_m == pytest.approx(0.001)
    assert frame.intrinsics.fx == pytest.approx(SMALL.fx, rel=1e-6)
    assert frame.depth_mm.shape == (SMALL.height, SMALL.width)


def test_no_camera_connected_is_a_clear_error():
    rs = import_pyrealsense2()

    if len(rs.context().query_devices()) > 0:
        pytest.skip("a RealSense is connected to this machine")
    with pytest.raises(NoCameraError, match="no RealSense camera is connected"):
        RealSenseSource(RealSenseSettings()).start()


def test_missing_recording_is_a_clear_error(tmp_path):
    with pytest.raises(NoCameraError, match="does not exist"):
        RealSenseSource(RealSenseSettings(recording=tmp_path / "nope.db3")).start()


def test_usb2_link_is_refused_and_usb3_accepted():
    with pytest.raises(UsbLinkError, match="USB 3"):
        check_usb_link("2.1", "123")
    check_usb_link("3.2")


def test_frames_stopping_raises_camera_lost_on_a_live_source(recording):
    settings = RealSenseSettings(recording=recording, realtime=False, timeout_s=0.2)
    with RealSenseSource(settings) as source:
        list(source.frames())
        # A live camera whose frames stop: the same timeout, without the end-of-file excuse.
        source.settings = RealSenseSettings(timeout_s=0.2)
        with pytest.raises(CameraLostError, match="no frames"):
            source.read()


def test_depth_scale_conversion_keeps_invalid_zero():
    raw = np.array([[0, 500, 1000]], np.uint16)
    assert depth_to_mm(raw, 0.002).tolist() == [[0, 1000, 2000]]


class ScriptedCamera:
    """Stands in for a started RealSenseSource: frames put in arrive; an empty queue times out."""

    def __init__(self, timeout_s: float = 0.05) -> None:
        import queue

        self.settings = RealSenseSettings(timeout_s=timeout_s)
        self.frames: "queue.Queue" = queue.Queue()
        self.count = 0

    def read(self):
        import queue

        try:
            frame = self.frames.get(timeout=self.settings.timeout_s)
        except queue.Empty:
            raise CameraLostError("no frames from the RealSense for 0.1 s") from None
        self.count += 1
        return frame

    def playback_finished(self) -> bool:
        return False

    def stop(self) -> None:
        pass


def test_camera_lost_publishes_nothing_logs_once_and_recovers(bus_pair, sim_frames, caplog):
    listener_bus, node_bus = bus_pair
    listener = Node("listener", listener_bus)
    got = []
    arrived = threading.Condition()

    def on_frame(r):
        with arrived:
            got.append(r)
            arrived.notify_all()

    listener.subscribe("camera/rgbd", on_frame)
    camera = ScriptedCamera()
    node = RealSenseNode(node_bus, source=camera)
    try:
        from bus.wait import wait_for_match

        assert wait_for_match(node.publisher("camera/rgbd"))
        camera.frames.put(sim_frames[0])
        with arrived:
            assert arrived.wait_for(lambda: len(got) == 1, 5.0)
        assert node.lost_event.wait(5.0)  # the queue ran dry: lost
        published = node.stats()["camera/rgbd"]["published"]
        camera.frames.put(sim_frames[1])
        with arrived:
            assert arrived.wait_for(lambda: len(got) == 2, 5.0)
        assert published == 1
        assert node.outages >= 1
    finally:
        node.close()
        listener.close()
    lost_logs = [r for r in caplog.records if "camera lost" in r.getMessage()]
    assert lost_logs and lost_logs[0].levelname == "ERROR"
    assert any("camera back" in r.getMessage() for r in caplog.records)
