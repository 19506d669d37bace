"""Foxglove well-known messages derived from sk8o's bus messages, for recordings and the live view.

A user who opens a recording straight in Foxglove (or Lichtblick) should see the run without sk8o:
the map, where the robot thinks it is and where it truly is, its path, goal and carrot, the camera,
the tree and the decisions. sk8o's own messages stay on the bus unchanged (they are what replay and
rerun need); this module derives the Foxglove ones from them, in one place, so a recording and
`sk8o view` show the same channels under the same names and one layout serves both:

| derived topic          | schema                    | from                                    |
|------------------------|---------------------------|-----------------------------------------|
| `tf`                   | foxglove.FrameTransforms  | slam/pose: map -> base_link -> camera;  |
|                        |                           | sim/truth: map -> base_link_truth       |
| `slam/pose_in_map`     | foxglove.PoseInFrame      | slam/pose                               |
| `sim/truth_in_map`     | foxglove.PoseInFrame      | sim/truth                               |
| `plan/markers`         | foxglove.SceneUpdate      | plan/path, executive/status, the carrot |
| `sim/objects`          | foxglove.SceneUpdate      | sim/truth objects: people, placed boxes |
| `executive/tree_text`  | sk8o.TreeText             | executive/tree                          |
| `executive/log`        | foxglove.Log              | executive/tree (each status change)     |
| `camera/colour`        | foxglove.CompressedImage  | camera/rgbd (JPEG), 5 Hz                |
| `camera/depth`         | foxglove.RawImage (16UC1) | camera/rgbd, 1 Hz                       |
| `camera/calibration`   | foxglove.CameraCalibration| camera/rgbd, with each colour image     |

Header stamps are the source message's stamps; the caller logs every derived message at its source's
log time, so the two time bases never part. Camera images are rate-limited by their frame stamps
(``camera_period_s``, ``depth_period_s``): the camera is the one channel whose size could swamp a
recording (benchmarks/recording.py measures its share). `sim/objects` exists only in runs with people
or objects placed during the run, and only changes go out: each update holds every object there is then
(a viewer that jumps to a time needs only the latest), and deletes those gone since the one before.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Callable

import numpy as np
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneEntityDeletion_pb2 import SceneEntityDeletion
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.message import DecodeError, Message

from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import TOPICS
from common.treewalk import walk_snapshot

MAP_FRAME = "map"
BASE_FRAME = "base_link"
CAMERA_FRAME = "camera"
TRUTH_FRAME = "base_link_truth"

TF_TOPIC = "tf"
POSE_TOPIC = "slam/pose_in_map"
TRUTH_TOPIC = "sim/truth_in_map"
MARKERS_TOPIC = "plan/markers"
OBJECTS_TOPIC = "sim/objects"
TREE_TEXT_TOPIC = "executive/tree_text"
LOG_TOPIC = "executive/log"
COLOUR_TOPIC = "camera/colour"
DEPTH_TOPIC = "camera/depth"
CALIBRATION_TOPIC = "camera/calibration"

DEFAULT_CAMERA_PERIOD_S = 0.2  # colour at 5 Hz of the camera's 15: enough to see (JPEG, ~60 kB)
DEFAULT_DEPTH_PERIOD_S = 1.0  # depth at 1 Hz: raw 16-bit depth barely compresses (~400 kB at 640x480)
JPEG_QUALITY = 80
PERSON_COLOUR = Color(r=0.0, g=0.63, b=0.67, a=0.8)  # debug/plot.py's teal
PLACED_COLOUR = Color(r=0.67, g=0.35, b=0.12, a=0.6)  # and its brown
LABEL_COLOUR = Color(r=1.0, g=1.0, b=1.0, a=1.0)

# Which derived channels each bus topic can produce (for advertising them before any message).
DERIVED_CHANNELS: dict[str, tuple[tuple[str, type[Message]], ...]] = {
    "slam/pose": ((POSE_TOPIC, PoseInFrame), (TF_TOPIC, FrameTransforms)),
    "sim/truth": ((TRUTH_TOPIC, PoseInFrame), (TF_TOPIC, FrameTransforms), (OBJECTS_TOPIC, SceneUpdate)),
    "plan/path": ((MARKERS_TOPIC, SceneUpdate),),
    "executive/status": ((MARKERS_TOPIC, SceneUpdate),),
    "executive/tree": ((TREE_TEXT_TOPIC, m.TreeText), (LOG_TOPIC, Log), (MARKERS_TOPIC, SceneUpdate)),
    "camera/rgbd": ((COLOUR_TOPIC, CompressedImage), (DEPTH_TOPIC, RawImage),
                    (CALIBRATION_TOPIC, CameraCalibration)),
}
DERIVED_TYPES: dict[str, type[Message]] = {t: mt for pairs in DERIVED_CHANNELS.values() for t, mt in pairs}
assert not set(DERIVED_TYPES) & set(TOPICS), "a derived topic must not shadow a bus topic"


@dataclass(frozen=True)
class Derived:
    """One derived Foxglove message, serialized, for the source message's log time."""

    topic: str
    message_type: type[Message]
    data: bytes


def _yaw_quaternion(yaw_rad: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, float(np.sin(yaw_rad / 2.0)), float(np.cos(yaw_rad / 2.0)))


def _pose_in_frame(stamp_ns: int, pose: m.Pose2D) -> PoseInFrame:
    p = PoseInFrame(frame_id=MAP_FRAME)
    p.timestamp.FromNanoseconds(stamp_ns)
    p.pose.position.x, p.pose.position.y = pose.x_m, pose.y_m
    (p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z,
     p.pose.orientation.w) = _yaw_quaternion(pose.yaw_rad)
    return p


def _transform(stamp_ns: int, parent: str, child: str, xyz: np.ndarray, xyzw: np.ndarray) -> FrameTransform:
    t = FrameTransform(parent_frame_id=parent, child_frame_id=child)
    t.timestamp.FromNanoseconds(stamp_ns)
    t.translation.x, t.translation.y, t.translation.z = (float(v) for v in xyz)
    t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w = (float(v) for v in xyzw)
    return t


def _base_transform(stamp_ns: int, child: str, pose: m.Pose2D) -> FrameTransform:
    return _transform(stamp_ns, MAP_FRAME, child, np.array([pose.x_m, pose.y_m, 0.0]),
                      np.array(_yaw_quaternion(pose.yaw_rad)))


def object_entity(stamp_ns: int, obj: m.SimObject) -> SceneEntity:
    """A person or cylinder as an upright cylinder, a box as a turned cube, named above, in the map frame."""
    e = SceneEntity(id=f"{obj.kind}/{obj.name}", frame_id=MAP_FRAME)
    e.timestamp.FromNanoseconds(stamp_ns)
    e.metadata.add(key="kind", value=obj.kind)
    e.metadata.add(key="name", value=obj.name)
    shape = e.cubes.add(color=PLACED_COLOUR) if obj.kind == "box" else \
        e.cylinders.add(color=PERSON_COLOUR if obj.kind == "person" else PLACED_COLOUR)
    pose = obj.pose_map
    shape.pose.position.x, shape.pose.position.y = pose.x_m, pose.y_m
    shape.pose.position.z = obj.z_min_m + 0.5 * obj.height_m
    (shape.pose.orientation.x, shape.pose.orientation.y, shape.pose.orientation.z,
     shape.pose.orientation.w) = _yaw_quaternion(pose.yaw_rad)
    if obj.kind == "box":
        shape.size.x, shape.size.y = obj.size_x_m, obj.size_y_m
    else:
        shape.size.x = shape.size.y = 2.0 * obj.radius_m
    shape.size.z = obj.height_m
    label = e.texts.add(billboard=True, font_size=14.0, scale_invariant=True, color=LABEL_COLOUR, text=obj.name)
    label.pose.position.x, label.pose.position.y = pose.x_m, pose.y_m
    label.pose.position.z = obj.z_min_m + obj.height_m + 0.15
    label.pose.orientation.w = 1.0
    return e


def camera_in_base(pose: m.Pose2D, t_map_camera: m.Transform) -> tuple[np.ndarray, np.ndarray]:
    """base_link -> camera (translation, quaternion xyzw) from the map poses of both.

    The camera pose SLAM reports includes the robot's pitch and the camera's height; relative to
    the planar base it is what a robot model's fixed joint would be, give or take the lean. The base
    turns about z only, so undoing it is a 2-D rotation of the offset and one quaternion product
    (written out: scipy's rotations would cost every reader of a recording a third of a second
    of imports).
    """
    c, s = np.cos(pose.yaw_rad), np.sin(pose.yaw_rad)
    tr = t_map_camera.translation
    dx, dy = tr.x - pose.x_m, tr.y - pose.y_m
    offset = np.array([c * dx + s * dy, -s * dx + c * dy, tr.z])
    q = t_map_camera.rotation
    bx, by, bz, bw = (q.x, q.y, q.z, q.w) if (q.x or q.y or q.z or q.w) else (0.0, 0.0, 0.0, 1.0)
    norm = np.sqrt(bx * bx + by * by + bz * bz + bw * bw)
    bx, by, bz, bw = bx / norm, by / norm, bz / norm, bw / norm
    hz, hw = -np.sin(pose.yaw_rad / 2.0), np.cos(pose.yaw_rad / 2.0)  # the inverse yaw, (0, 0, hz, hw)
    return offset, np.array([hw * bx - hz * by, hw * by + hz * bx, hw * bz + hz * bw, hw * bw - hz * bz])


def tree_text(snap: m.TreeSnapshot) -> m.TreeText:
    """The tree as indented lines '[STATUS] name - feedback', parents above children."""
    lines = [f"{'  ' * depth}[{n.status}] {n.name}" + (f" - {n.feedback}" if n.feedback else "")
             for n, depth in walk_snapshot(snap)]
    c = snap.command
    command = f"{c.speed_mps:.2f} m/s, {np.degrees(c.yaw_rate_rps):.1f} deg/s ({c.source})"
    text = m.TreeText(tick=int(snap.tick), root=snap.root_status, command=command, lines=lines,
                      text=f"tick {snap.tick} root {snap.root_status}, command {command}\n" + "\n".join(lines))
    text.timestamp.CopyFrom(snap.timestamp)
    return text


class FoxgloveChannels:
    """Stateful deriver: the path, goal, carrot and node statuses carry from message to message.

    Feed it every bus message in log-time order (:meth:`derive`); call :meth:`reset` when a player
    jumps in time.
    """

    def __init__(self, camera_period_s: float = DEFAULT_CAMERA_PERIOD_S,
                 depth_period_s: float = DEFAULT_DEPTH_PERIOD_S, jpeg_quality: int = JPEG_QUALITY) -> None:
        self.camera_period_s = float(camera_period_s)
        self.depth_period_s = max(float(depth_period_s), self.camera_period_s)
        self.jpeg_quality = int(jpeg_quality)
        self.errors = 0  # source messages that could not be converted (counted, never raised)
        self._converters: dict[str, Callable[[Message], list[Derived]]] = {
            "slam/pose": self._pose, "sim/truth": self._truth, "plan/path": self._planned,
            "executive/status": self._status, "executive/tree": self._tree, "camera/rgbd": self._camera,
        }
        self.reset()

    def reset(self) -> None:
        self._path: np.ndarray | None = None
        self._goal: tuple[float, float] | None = None
        self._carrot_seen: tuple[float, float] | None = None  # the follower's last carrot
        self._carrot_xy: tuple[float, float] | None = None  # shown: while follow_carrot runs
        self._node_status: dict[int, str] = {}
        self._objects: dict[str, bytes] = {}  # entity id -> the object as last sent (sim/objects)
        self._last_camera_ns: int | None = None
        self._last_depth_ns: int | None = None

    def camera_due(self, stamp_ns: int) -> bool:
        """Whether a camera frame stamped ``stamp_ns`` would produce images (the rate limit), so a
        caller need not build the frame's message otherwise."""
        return _due(self._last_camera_ns, stamp_ns, self.camera_period_s)

    def wants(self, topic: str) -> bool:
        """Whether messages of ``topic`` can produce anything (others need not be decoded)."""
        return topic in self._converters

    def derive_bytes(self, topic: str, data: bytes) -> list[Derived]:
        """Derive from a serialized bus message; an undecodable or unconvertible one is counted."""
        convert = self._converters.get(topic)
        if convert is None:
            return []
        msg = TOPICS[topic].message_type()
        try:
            msg.ParseFromString(data)
        except DecodeError:
            self.errors += 1
            return []
        return self.derive(topic, msg)

    def derive(self, topic: str, msg: Message) -> list[Derived]:
        convert = self._converters.get(topic)
        if convert is None:
            return []
        try:
            return convert(msg)
        except (ValueError, TypeError):
            self.errors += 1
            return []

    # --- conversions ---------------------------------------------------------------------------
    def _pose(self, msg: Message) -> list[Derived]:
        assert isinstance(msg, m.SlamPose)
        stamp = msg.timestamp.ToNanoseconds()
        tfs = FrameTransforms()
        tfs.transforms.append(_base_transform(stamp, BASE_FRAME, msg.robot))
        xyz, xyzw = camera_in_base(msg.robot, msg.t_map_camera)
        tfs.transforms.append(_transform(stamp, BASE_FRAME, CAMERA_FRAME, xyz, xyzw))
        return [Derived(POSE_TOPIC, PoseInFrame, _pose_in_frame(stamp, msg.robot).SerializeToString()),
                Derived(TF_TOPIC, FrameTransforms, tfs.SerializeToString())]

    def _truth(self, msg: Message) -> list[Derived]:
        assert isinstance(msg, m.SimTruth)
        stamp = msg.timestamp.ToNanoseconds()
        tfs = FrameTransforms(transforms=[_base_transform(stamp, TRUTH_FRAME, msg.robot_map)])
        return [Derived(TRUTH_TOPIC, PoseInFrame, _pose_in_frame(stamp, msg.robot_map).SerializeToString()),
                Derived(TF_TOPIC, FrameTransforms, tfs.SerializeToString())] + self._sim_objects(stamp, msg)

    def _sim_objects(self, stamp_ns: int, msg: m.SimTruth) -> list[Derived]:
        """The people and placed objects when any of them moved, came or went since the last update."""
        now = {f"{o.kind}/{o.name}": o.SerializeToString() for o in msg.objects}
        if now == self._objects:
            return []
        scene = SceneUpdate()
        for gone in self._objects.keys() - now.keys():
            d = scene.deletions.add(id=gone, type=SceneEntityDeletion.MATCHING_ID)
            d.timestamp.FromNanoseconds(stamp_ns)
        scene.entities.extend(object_entity(stamp_ns, o) for o in msg.objects)
        self._objects = now
        return [Derived(OBJECTS_TOPIC, SceneUpdate, scene.SerializeToString())]

    def _planned(self, msg: Message) -> list[Derived]:
        assert isinstance(msg, m.PlannedPath)
        if msg.ok and len(msg.points):
            self._path = np.array([(p.x, p.y) for p in msg.points], dtype=float)
        self._goal = (msg.goal.x, msg.goal.y)
        return self._markers(msg.timestamp.ToNanoseconds())

    def _status(self, msg: Message) -> list[Derived]:
        assert isinstance(msg, m.MissionStatus)
        if msg.HasField("goal") and self._goal is None:
            self._goal = (msg.goal.x, msg.goal.y)
            return self._markers(msg.timestamp.ToNanoseconds())
        return []

    def _markers(self, stamp_ns: int) -> list[Derived]:
        """Path line, goal sphere and the carrot the follower is steering at (from the tree)."""
        if self._path is None and self._goal is None:
            return []
        scene = SceneUpdate()
        if self._path is not None and len(self._path) > 1:
            e = scene.entities.add(id="path", frame_id=MAP_FRAME)
            e.timestamp.FromNanoseconds(stamp_ns)
            line = e.lines.add(type=0, thickness=0.04, color=Color(r=0.7, g=0.0, b=0.7, a=1.0))
            for x, y in self._path:
                line.points.add(x=float(x), y=float(y), z=0.02)
        for name, xy, colour, size, z in (("goal", self._goal, Color(r=0.9, g=0.1, b=0.1, a=0.8), 0.2, 0.1),
                                          ("carrot", self._carrot_xy, Color(r=1.0, g=0.55, b=0.0, a=1.0), 0.12, 0.05)):
            if xy is None:
                continue
            e = scene.entities.add(id=name, frame_id=MAP_FRAME)
            e.timestamp.FromNanoseconds(stamp_ns)
            s = e.spheres.add(color=colour)
            s.pose.position.x, s.pose.position.y, s.pose.position.z = float(xy[0]), float(xy[1]), z
            s.pose.orientation.w = 1.0
            s.size.x = s.size.y = s.size.z = size
        return [Derived(MARKERS_TOPIC, SceneUpdate, scene.SerializeToString())]

    def _follow_carrot(self, msg: m.TreeSnapshot) -> list[Derived]:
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
        if carrot == self._carrot_xy:
            return []
        self._carrot_xy = carrot
        return self._markers(msg.timestamp.ToNanoseconds())

    def _tree(self, msg: Message) -> list[Derived]:
        assert isinstance(msg, m.TreeSnapshot)
        out = self._follow_carrot(msg)
        out.append(Derived(TREE_TEXT_TOPIC, m.TreeText, tree_text(msg).SerializeToString()))
        for n in msg.nodes:
            before = self._node_status.get(n.id)
            if before == n.status:
                continue
            self._node_status[n.id] = n.status
            if before is None and n.status == "INVALID":
                continue
            line = Log(level=Log.WARNING if n.status == "FAILURE" else Log.INFO, name=n.name,
                       message=f"{before or 'INVALID'} -> {n.status}" + (f": {n.feedback}" if n.feedback else ""))
            line.timestamp.CopyFrom(msg.timestamp)
            out.append(Derived(LOG_TOPIC, Log, line.SerializeToString()))
        return out

    def _camera(self, msg: Message) -> list[Derived]:
        import cv2  # here, not at the top: readers of recordings never encode images

        assert isinstance(msg, m.RgbdFrame)
        stamp = msg.timestamp.ToNanoseconds()
        if not self.camera_due(stamp):
            return []
        k = msg.intrinsics
        w, h = int(k.width), int(k.height)
        if w <= 0 or h <= 0 or len(msg.colour_rgb8) != w * h * 3 or len(msg.depth_u16) != w * h * 2:
            raise ValueError(f"camera/rgbd frame {msg.frame_index}: {w}x{h} does not match its image bytes")
        self._last_camera_ns = stamp
        out = []
        rgb = np.frombuffer(msg.colour_rgb8, np.uint8).reshape(h, w, 3)
        try:
            ok, jpeg = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                                    [cv2.IMWRITE_JPEG_QUALITY, self.jpeg_quality])
        except cv2.error as exc:
            raise ValueError(f"camera/rgbd frame {msg.frame_index}: JPEG encoding failed: {exc}") from None
        if not ok:
            raise ValueError(f"camera/rgbd frame {msg.frame_index}: JPEG encoding failed")
        colour = CompressedImage(frame_id=CAMERA_FRAME, format="jpeg", data=jpeg.tobytes())
        colour.timestamp.CopyFrom(msg.timestamp)
        out.append(Derived(COLOUR_TOPIC, CompressedImage, colour.SerializeToString()))
        if _due(self._last_depth_ns, stamp, self.depth_period_s):
            self._last_depth_ns = stamp
            depth = RawImage(frame_id=CAMERA_FRAME, width=w, height=h, encoding="16UC1", step=2 * w,
                             data=msg.depth_u16)
            depth.timestamp.CopyFrom(msg.timestamp)
            out.append(Derived(DEPTH_TOPIC, RawImage, depth.SerializeToString()))
        calib = CameraCalibration(frame_id=CAMERA_FRAME, width=w, height=h, distortion_model="plumb_bob",
                                  D=list(k.distortion) or [0.0] * 5,
                                  K=[k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
                                  R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                                  P=[k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0])
        calib.timestamp.CopyFrom(msg.timestamp)
        out.append(Derived(CALIBRATION_TOPIC, CameraCalibration, calib.SerializeToString()))
        return out


def _due(last_ns: int | None, stamp_ns: int, period_s: float) -> bool:
    """Whether ``period_s`` has passed since ``last_ns`` (a stamp going backwards restarts: a seek)."""
    return last_ns is None or not 0 <= stamp_ns - last_ns < period_s * 1e9


__all__ = ["CALIBRATION_TOPIC", "COLOUR_TOPIC", "DEPTH_TOPIC", "DERIVED_CHANNELS", "DERIVED_TYPES",
           "Derived", "FoxgloveChannels", "LOG_TOPIC", "MARKERS_TOPIC", "OBJECTS_TOPIC", "POSE_TOPIC", "TF_TOPIC",
           "TREE_TEXT_TOPIC", "TRUTH_TOPIC", "object_entity", "tree_text"]
