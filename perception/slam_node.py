"""`sk8o node slam`: camera/rgbd in, slam/pose and slam/tracking out, in the floor-aligned map frame.

The node waits for `perception/floor` before it publishes poses: SLAM's own frame is the first
camera's, and only the floor plane turns it into the map frame planning and control use.
"""

from __future__ import annotations

import threading

from bus import Bus, Clock, Node
from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import BadFrameError, frame_from_msg
from common.geometry import make_transform, rotation_from_quaternion
from common.received import Received
from perception.floor_anchor import FloorAnchor
from perception.slam import SlamCore
from perception.slam.messages import TRACKING_STATE, new_map_id, pose_message, slam_tracking_message

TRACKING_PERIOD_NS = 1_000_000_000


class SlamNode(Node):
    def __init__(self, bus: Bus | None = None, clock: Clock | None = None, backend: str = "orb",
                 config: dict | None = None, owns_bus: bool | None = None) -> None:
        super().__init__("slam", bus, clock, owns_bus)
        self.core = SlamCore(backend, config)
        self.anchor = FloorAnchor()
        self.aligned = False
        self.map_id = ""
        self.bad_frames = 0
        self._frame: Received | None = None
        self._last_seq = 0
        self._last_sender = ""
        self._last_state: m.TrackingStatus.State | None = None
        self._last_tracking_ns = 0
        self._wake = threading.Event()
        self.subscribe("camera/rgbd", self._on_frame)
        self.subscribe("perception/floor", self._on_floor)
        self._worker = threading.Thread(target=self._run, name="slam-track", daemon=True)
        self._worker.start()
        self._threads.append(self._worker)  # joined by close(): a live worker at exit aborts the process

    def _on_frame(self, r: Received) -> None:
        self._frame = r  # newest only: tracking a stale frame helps nobody
        self._wake.set()

    def _on_floor(self, r: Received) -> None:
        f = r.msg
        if f.valid and not self.aligned:
            q = f.r_floor_camera
            self.core.set_floor_alignment(make_transform(rotation_from_quaternion(q.x, q.y, q.z, q.w),
                                                         (0.0, 0.0, f.camera_height_m)))
            self.map_id = new_map_id()  # this map's frame; a restarted SLAM has another
            self.aligned = True

    def _run(self) -> None:
        while not self.stop_event.is_set():
            if not self._wake.wait(0.2):
                continue
            self._wake.clear()
            r = self._frame
            if r is None or r.seq == self._last_seq:
                continue
            if 0 < self._last_seq < r.seq and r.sender == self._last_sender:
                self.count_skipped("camera/rgbd", r.seq - self._last_seq - 1)
            self._last_seq, self._last_sender = r.seq, r.sender
            try:
                self.process(r.msg)
            except Exception as exc:  # noqa: BLE001 - keep tracking the next frame
                self._report("slam", f"{type(exc).__name__}: {exc}")

    def process(self, msg: m.RgbdFrame) -> None:
        try:
            frame = frame_from_msg(msg)
        except BadFrameError as exc:
            self.bad_frames += 1
            self._report("camera/rgbd", str(exc))
            return
        out = self.core.process(frame)
        stamp = frame.stamp_ns
        state = TRACKING_STATE[out.state]
        published_pose = out.state.has_pose and self.aligned
        if published_pose:
            T = self.anchor.correct(frame, out.T_map_camera)
            self.publish("slam/pose", pose_message(T, stamp, out.rates, "slam", self.map_id), stamp)
        # Every frame yields a pose or a tracking status, so the arbiter and the bridge can tell a
        # SLAM that lost track (it keeps talking) from one that died (silence).
        if (not published_pose or state != self._last_state
                or stamp - self._last_tracking_ns >= TRACKING_PERIOD_NS):
            self.publish("slam/tracking", slam_tracking_message(out, self.core.backend), stamp)
            self._last_state, self._last_tracking_ns = state, stamp


def run_slam_node(bus_config=None, backend: str = "orb", clock: Clock | None = None) -> int:
    node = SlamNode(Bus(bus_config), clock, backend=backend, owns_bus=True)
    node.spin()
    return 0
