"""The Foxglove view: the live bus or a recording on a Foxglove WebSocket server (foxglove-sdk).

Bus messages become Foxglove channels: the grid as is (it already is a foxglove.Grid), poses as
PoseInFrame plus FrameTransforms (map -> base_link, map -> camera), the planned path, goal and carrot
as a SceneUpdate, camera frames as RawImage (colour rgb8, depth 16UC1), the tree as readable text
(JSON with one line per node) and every other registry topic unchanged with its protobuf schema.
A recording plays with play / pause / seek / speed from the Foxglove app's playback controls.
"""

from __future__ import annotations

import bisect
import json
import logging
import threading
import time
from pathlib import Path
from typing import Callable

import foxglove
import numpy as np
from foxglove.websocket import Capability, PlaybackCommand, PlaybackControlRequest, PlaybackState, PlaybackStatus
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.message import DecodeError, Message
from mcap_protobuf.schema import build_file_descriptor_set

from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import TOPICS
from common.recording import RecordedMessage
from debug.scan import scan
from debug.treewalk import walk_snapshot

log = logging.getLogger("sk8o.view")

# Foxglove topics the view derives from bus topics (the bus topics also pass through unchanged).
POSE_TOPIC = "/slam/pose_in_map"
TRUTH_TOPIC = "/sim/truth_in_map"
TF_TOPIC = "/tf"
MARKERS_TOPIC = "/plan/markers"
TREE_TEXT_TOPIC = "/executive/tree_text"
LOG_TOPIC = "/executive/log"
COLOUR_TOPIC = "/camera/colour"
DEPTH_TOPIC = "/camera/depth"
TREE_TEXT_SCHEMA = {"type": "object", "properties": {
    "tick": {"type": "integer"}, "root": {"type": "string"}, "command": {"type": "string"},
    "text": {"type": "string"}, "lines": {"type": "array", "items": {"type": "string"}}}}


def _pose_in_frame(stamp_ns: int, x: float, y: float, z: float, q: tuple[float, float, float, float]) -> PoseInFrame:
    p = PoseInFrame(frame_id="map")
    p.timestamp.FromNanoseconds(stamp_ns)
    p.pose.position.x, p.pose.position.y, p.pose.position.z = x, y, z
    p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w = q
    return p


def _yaw_quaternion(yaw_rad: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, float(np.sin(yaw_rad / 2.0)), float(np.cos(yaw_rad / 2.0)))


def tree_text(snap: m.TreeSnapshot) -> dict:
    """The tree as indented lines '[STATUS] name - feedback', parents above children."""
    lines = [f"{'  ' * depth}[{n.status}] {n.name}" + (f" - {n.feedback}" if n.feedback else "")
             for n, depth in walk_snapshot(snap)]
    c = snap.command
    command = f"{c.speed_mps:.2f} m/s, {np.degrees(c.yaw_rate_rps):.1f} deg/s ({c.source})"
    return {"tick": int(snap.tick), "root": snap.root_status, "command": command, "lines": lines,
            "text": f"tick {snap.tick} root {snap.root_status}, command {command}\n" + "\n".join(lines)}


class FoxgloveBridge:
    """Turns bus messages into Foxglove channel messages (one channel per Foxglove topic)."""

    def __init__(self, context: foxglove.Context) -> None:
        self.context = context
        self._channels: dict[str, foxglove.Channel] = {}
        self._schemas: dict[str, foxglove.Schema] = {}
        self._path: np.ndarray | None = None
        self._goal: tuple[float, float] | None = None
        self._carrot_seen: tuple[float, float] | None = None  # the follower's last carrot
        self._carrot_xy: tuple[float, float] | None = None  # shown: while follow_carrot runs
        self._node_status: dict[int, str] = {}
        self.errors = 0
        self.logged: dict[str, int] = {}

    def reset(self) -> None:
        """Forget derived state (path, goal, node statuses): playback jumped in time."""
        self._path = None
        self._goal = None
        self._carrot_seen = self._carrot_xy = None
        self._node_status.clear()

    def _proto_channel(self, topic: str, message_type: type[Message]) -> foxglove.Channel:
        if topic not in self._channels:
            name = message_type.DESCRIPTOR.full_name
            if name not in self._schemas:
                self._schemas[name] = foxglove.Schema(
                    name=name, encoding="protobuf",
                    data=build_file_descriptor_set(message_type).SerializeToString())
            self._channels[topic] = foxglove.Channel(topic, schema=self._schemas[name], message_encoding="protobuf",
                                                     context=self.context)
        return self._channels[topic]

    def _json_channel(self, topic: str, schema: dict) -> foxglove.Channel:
        if topic not in self._channels:
            self._channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="json",
                                                     context=self.context)
        return self._channels[topic]

    def _log(self, topic: str, message_type: type[Message], data: bytes, log_time_ns: int) -> None:
        self._proto_channel(topic, message_type).log(data, log_time=log_time_ns)
        self.logged[topic] = self.logged.get(topic, 0) + 1

    def advertise(self, topics: list[str]) -> None:
        """Declare the channels a recording will use, so clients can subscribe before playback."""
        for name in topics:
            t = TOPICS.get(name)
            if t is None:
                continue
            if name != "camera/rgbd":
                self._proto_channel("/" + name, t.message_type)
            for topic, mt in _DERIVED.get(name, ()):
                self._proto_channel(topic, mt)
            if name == "executive/tree":
                self._json_channel(TREE_TEXT_TOPIC, TREE_TEXT_SCHEMA)

    def handle(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """One bus message (serialized) at ``log_time_ns``; a bad one is counted and skipped."""
        t = TOPICS.get(topic)
        if t is None:
            return
        try:
            if topic != "camera/rgbd":
                self._log("/" + topic, t.message_type, data, log_time_ns)
            convert = _CONVERTERS.get(topic)
            if convert is not None:
                msg = t.message_type()
                msg.ParseFromString(data)
                convert(self, msg, log_time_ns)
        except (DecodeError, ValueError) as exc:
            self.errors += 1
            log.debug("%s: message skipped: %s", topic, exc)

    # --- conversions ---------------------------------------------------------------------------
    def _pose(self, msg: m.SlamPose, log_time_ns: int) -> None:
        stamp = msg.timestamp.ToNanoseconds()
        r = msg.robot
        self._log(POSE_TOPIC, PoseInFrame, _pose_in_frame(stamp, r.x_m, r.y_m, 0.0,
                                                          _yaw_quaternion(r.yaw_rad)).SerializeToString(), log_time_ns)
        tfs = FrameTransforms()
        base = tfs.transforms.add(parent_frame_id="map", child_frame_id="base_link")
        base.timestamp.FromNanoseconds(stamp)
        base.translation.x, base.translation.y = r.x_m, r.y_m
        base.rotation.x, base.rotation.y, base.rotation.z, base.rotation.w = _yaw_quaternion(r.yaw_rad)
        cam = tfs.transforms.add(parent_frame_id="map", child_frame_id="camera")
        cam.timestamp.FromNanoseconds(stamp)
        tr, q = msg.t_map_camera.translation, msg.t_map_camera.rotation
        cam.translation.x, cam.translation.y, cam.translation.z = tr.x, tr.y, tr.z
        cam.rotation.x, cam.rotation.y, cam.rotation.z, cam.rotation.w = q.x, q.y, q.z, q.w or 1.0
        self._log(TF_TOPIC, FrameTransforms, tfs.SerializeToString(), log_time_ns)

    def _truth(self, msg: m.SimTruth, log_time_ns: int) -> None:
        r = msg.robot_map
        self._log(TRUTH_TOPIC, PoseInFrame, _pose_in_frame(msg.timestamp.ToNanoseconds(), r.x_m, r.y_m, 0.0,
                                                           _yaw_quaternion(r.yaw_rad)).SerializeToString(),
                  log_time_ns)

    def _planned(self, msg: m.PlannedPath, log_time_ns: int) -> None:
        if msg.ok and len(msg.points):
            self._path = np.array([(p.x, p.y) for p in msg.points], dtype=float)
        self._goal = (msg.goal.x, msg.goal.y)
        self._markers(msg.timestamp.ToNanoseconds(), log_time_ns)

    def _status(self, msg: m.MissionStatus, log_time_ns: int) -> None:
        if msg.HasField("goal") and self._goal is None:
            self._goal = (msg.goal.x, msg.goal.y)

    def _markers(self, stamp_ns: int, log_time_ns: int) -> None:
        """Path line, goal sphere and the carrot the follower is steering at (from the tree)."""
        if self._path is None and self._goal is None:
            return
        scene = SceneUpdate()
        if self._path is not None and len(self._path) > 1:
            e = scene.entities.add(id="path", frame_id="map")
            e.timestamp.FromNanoseconds(stamp_ns)
            line = e.lines.add(type=0, thickness=0.04, color=Color(r=0.7, g=0.0, b=0.7, a=1.0))
            for x, y in self._path:
                line.points.add(x=float(x), y=float(y), z=0.02)
        if self._goal is not None:
            e = scene.entities.add(id="goal", frame_id="map")
            e.timestamp.FromNanoseconds(stamp_ns)
            s = e.spheres.add(color=Color(r=0.9, g=0.1, b=0.1, a=0.8))
            s.pose.position.x, s.pose.position.y, s.pose.position.z = self._goal[0], self._goal[1], 0.1
            s.pose.orientation.w = 1.0
            s.size.x = s.size.y = s.size.z = 0.2
        carrot = self._carrot_xy
        if carrot is not None:
            e = scene.entities.add(id="carrot", frame_id="map")
            e.timestamp.FromNanoseconds(stamp_ns)
            s = e.spheres.add(color=Color(r=1.0, g=0.55, b=0.0, a=1.0))
            s.pose.position.x, s.pose.position.y, s.pose.position.z = float(carrot[0]), float(carrot[1]), 0.05
            s.pose.orientation.w = 1.0
            s.size.x = s.size.y = s.size.z = 0.12
        self._log(MARKERS_TOPIC, SceneUpdate, scene.SerializeToString(), log_time_ns)

    def _follow_carrot(self, msg: m.TreeSnapshot, log_time_ns: int) -> None:
        """The carrot `follow_carrot` wrote this tick (blackboard `carrot`), shown while it runs."""
        for change in msg.blackboard_changes:
            if change.key == "carrot":
                try:
                    x, y = json.loads(change.value)
                    self._carrot_seen = (float(x), float(y))
                except (ValueError, TypeError):
                    self._carrot_seen = None
        following = any(n.kind == "follow_carrot" and n.status == "RUNNING" for n in msg.nodes)
        carrot = self._carrot_seen if following else None
        if carrot != self._carrot_xy:
            self._carrot_xy = carrot
            self._markers(msg.timestamp.ToNanoseconds(), log_time_ns)

    def _tree(self, msg: m.TreeSnapshot, log_time_ns: int) -> None:
        self._follow_carrot(msg, log_time_ns)
        self._json_channel(TREE_TEXT_TOPIC, TREE_TEXT_SCHEMA).log(tree_text(msg), log_time=log_time_ns)
        self.logged[TREE_TEXT_TOPIC] = self.logged.get(TREE_TEXT_TOPIC, 0) + 1
        for n in msg.nodes:
            before = self._node_status.get(n.id)
            if before == n.status:
                continue
            self._node_status[n.id] = n.status
            if before is None and n.status == "INVALID":
                continue
            line = Log(level=Log.WARNING if n.status == "FAILURE" else Log.INFO, name=n.name,
                       message=f"{before or 'INVALID'} -> {n.status}" + (f": {n.feedback}" if n.feedback else ""))
            line.timestamp.FromNanoseconds(msg.timestamp.ToNanoseconds())
            self._log(LOG_TOPIC, Log, line.SerializeToString(), log_time_ns)

    def _camera(self, msg: m.RgbdFrame, log_time_ns: int) -> None:
        from common.camera import BadFrameError, frame_from_msg

        try:
            frame = frame_from_msg(msg)
        except BadFrameError as exc:
            raise ValueError(str(exc)) from exc
        h, w = frame.depth_mm.shape
        for topic, encoding, data, step in ((COLOUR_TOPIC, "rgb8", msg.colour_rgb8, 3 * w),
                                            (DEPTH_TOPIC, "16UC1", msg.depth_u16, 2 * w)):
            img = RawImage(frame_id="camera", width=w, height=h, encoding=encoding, step=step, data=data)
            img.timestamp.FromNanoseconds(frame.stamp_ns)
            self._log(topic, RawImage, img.SerializeToString(), log_time_ns)


_CONVERTERS: dict[str, Callable[[FoxgloveBridge, Message, int], None]] = {
    "slam/pose": FoxgloveBridge._pose,
    "sim/truth": FoxgloveBridge._truth,
    "plan/path": FoxgloveBridge._planned,
    "executive/status": FoxgloveBridge._status,
    "executive/tree": FoxgloveBridge._tree,
    "camera/rgbd": FoxgloveBridge._camera,
}
_DERIVED: dict[str, tuple[tuple[str, type[Message]], ...]] = {
    "slam/pose": ((POSE_TOPIC, PoseInFrame), (TF_TOPIC, FrameTransforms)),
    "sim/truth": ((TRUTH_TOPIC, PoseInFrame),),
    "plan/path": ((MARKERS_TOPIC, SceneUpdate),),
    "executive/tree": ((LOG_TOPIC, Log), (MARKERS_TOPIC, SceneUpdate)),
    "camera/rgbd": ((COLOUR_TOPIC, RawImage), (DEPTH_TOPIC, RawImage)),
}


class RecordingPlayer:
    """Plays a recording into a bridge, driven by the Foxglove app's playback controls."""

    def __init__(self, path: str | Path, bridge: FoxgloveBridge, rate: float = 1.0, loop: bool = False) -> None:
        self.rec = scan(path, ("*",))
        if not self.rec.messages:
            raise ValueError(f"{path}: the recording has no messages to play")
        self.messages: list[RecordedMessage] = self.rec.messages
        self.times = [r.log_time_ns for r in self.messages]
        self.bridge = bridge
        self.rate = rate
        self.loop = loop
        self.server: foxglove.WebSocketServer | None = None
        self._cond = threading.Condition()
        self._playing = False
        self._index = 0
        self._anchor: tuple[int, float] | None = None
        self._stopped = False
        self._did_seek = False
        self.finished = threading.Event()

    @property
    def time_range(self) -> tuple[int, int]:
        return self.times[0], self.times[-1]

    def current_time(self) -> int:
        return self.times[min(self._index, len(self.times) - 1)]

    def state(self, request_id: str | None = None) -> PlaybackState:
        if self._index >= len(self.messages):
            status = PlaybackStatus.Ended
        else:
            status = PlaybackStatus.Playing if self._playing else PlaybackStatus.Paused
        did_seek, self._did_seek = self._did_seek, False
        return PlaybackState(status=status, current_time=self.current_time(), playback_speed=self.rate,
                             did_seek=did_seek, request_id=request_id)

    def play(self) -> None:
        with self._cond:
            if self._index >= len(self.messages):
                self._index = 0
            self._playing = True
            self._anchor = None
            self._cond.notify_all()

    def pause(self) -> None:
        with self._cond:
            self._playing = False
            self._cond.notify_all()

    def seek(self, t_ns: int) -> None:
        """Continue from the first message at or after ``t_ns`` (the latest grid and path before it
        are sent again, so the scene is complete at once)."""
        with self._cond:
            self._index = bisect.bisect_left(self.times, int(t_ns))
            self._anchor = None
            self._did_seek = True
            self.bridge.reset()
            for topic in ("map/grid", "plan/path", "executive/status"):
                earlier = [r for r in self.messages[:self._index] if r.topic == topic]
                if earlier:
                    self.bridge.handle(topic, earlier[-1].data, earlier[-1].log_time_ns)
            self._cond.notify_all()

    def set_rate(self, rate: float) -> None:
        if rate > 0:
            with self._cond:
                self.rate = float(rate)
                self._anchor = None

    def on_request(self, req: PlaybackControlRequest) -> PlaybackState:
        if req.seek_time is not None:
            self.seek(req.seek_time)
        self.set_rate(req.playback_speed)
        if req.playback_command == PlaybackCommand.Play:
            self.play()
        elif req.playback_command == PlaybackCommand.Pause:
            self.pause()
        return self.state(req.request_id)

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify_all()

    def run(self) -> None:
        """Playback loop (its own thread): messages at their recorded pace times the rate."""
        last_time_sent = 0.0
        while True:
            with self._cond:
                while not self._stopped and (not self._playing or self._index >= len(self.messages)):
                    self._cond.wait(0.2)
                if self._stopped:
                    return
                r = self.messages[self._index]
                if self._anchor is None:
                    self._anchor = (r.log_time_ns, time.monotonic())
                due_s = self._anchor[1] + (r.log_time_ns - self._anchor[0]) / 1e9 / self.rate
                remaining_s = due_s - time.monotonic()
                if remaining_s > 0:
                    self._cond.wait(min(remaining_s, 0.1))
                    continue
                self._index += 1
                ended = self._index >= len(self.messages)
            self.bridge.handle(r.topic, r.data, r.log_time_ns)
            if self.server is not None and time.monotonic() - last_time_sent > 0.05:
                self.server.broadcast_time(r.log_time_ns)
                last_time_sent = time.monotonic()
            if ended:
                if self.loop:
                    self.seek(self.times[0])
                    continue
                with self._cond:
                    self._playing = False
                if self.server is not None:
                    self.server.broadcast_playback_state(self.state())
                self.finished.set()


class _Listener(foxglove.websocket.ServerListener):
    def __init__(self, player: RecordingPlayer | None, autoplay: bool) -> None:
        self.player = player
        self.autoplay = autoplay
        self.subscriptions = 0

    def on_subscribe(self, client, channel) -> None:  # noqa: ARG002
        self.subscriptions += 1
        if self.player is not None and self.autoplay:
            self.autoplay = False  # first subscriber starts playback once; after that the app decides
            self.player.play()

    def on_playback_control_request(self, playback_control_request: PlaybackControlRequest):
        if self.player is None:
            return None
        return self.player.on_request(playback_control_request)


class FoxgloveView:
    """A running Foxglove server fed by a recording (``path``) or by the caller (live bus)."""

    def __init__(self, path: str | Path | None = None, host: str = "127.0.0.1", port: int = 8765,
                 rate: float = 1.0, loop: bool = False, autoplay: bool = True, name: str = "sk8o") -> None:
        self.context = foxglove.Context()
        self.bridge = FoxgloveBridge(self.context)
        self.player = RecordingPlayer(path, self.bridge, rate, loop) if path is not None else None
        self.listener = _Listener(self.player, autoplay)
        if self.player is not None:
            self.bridge.advertise(sorted(self.player.rec.topics))
            self.server = foxglove.start_server(
                name=name, host=host, port=port, context=self.context, server_listener=self.listener,
                capabilities=[Capability.Time, Capability.PlaybackControl],
                playback_time_range=self.player.time_range)
            self.player.server = self.server
            self._thread: threading.Thread | None = threading.Thread(
                target=self.player.run, name="foxglove-playback", daemon=True)
            self._thread.start()
        else:
            self.bridge.advertise(list(TOPICS))
            self.server = foxglove.start_server(name=name, host=host, port=port, context=self.context,
                                                server_listener=self.listener, capabilities=[Capability.Time])
            self._thread = None

    @property
    def port(self) -> int:
        return self.server.port

    def handle(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Live input: one bus message."""
        self.bridge.handle(topic, data, log_time_ns)

    def close(self) -> None:
        if self.player is not None:
            self.player.stop()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.server.stop()


def serve_live(view: FoxgloveView, node, stop: threading.Event) -> None:
    """Feed every sk8o/<robot>/** message of ``node``'s session to the view until ``stop``."""
    from bus_schemas.registry import split_key

    def on_sample(sample) -> None:
        try:
            _, name = split_key(str(sample.key_expr))
            view.handle(name, sample.payload.to_bytes(), node.clock.now_ns())
        except Exception as exc:  # noqa: BLE001 - a Zenoh callback must never raise
            view.bridge.errors += 1
            log.debug("live sample skipped: %s", exc)

    sub = node.bus.session.declare_subscriber(f"sk8o/{node.bus.robot}/**", on_sample)
    last_time = 0.0
    try:
        while not stop.wait(0.1):
            now = time.monotonic()
            if now - last_time >= 0.5:
                view.server.broadcast_time(node.clock.now_ns())
                last_time = now
    finally:
        sub.undeclare()


__all__ = ["FoxgloveView", "FoxgloveBridge", "RecordingPlayer", "serve_live", "tree_text"]
