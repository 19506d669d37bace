"""The topic registry: every bus topic, its message type and how it is consumed.

Recorder, replay, inspection, echo and the viewer all read this one table. Adding a topic is one
line here plus its message in a .proto file.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Type

from foxglove_schemas_protobuf.Grid_pb2 import Grid
from foxglove_schemas_protobuf.Log_pb2 import Log
from google.protobuf.message import Message

from bus_schemas import sk8o_msgs_pb2 as m

KEY_PREFIX = "sk8o"
DEFAULT_ROBOT = "sk8o"


class Rate(enum.Enum):
    """How a topic is consumed, which decides the subscriber's queue."""

    STREAM = "stream"  # every message matters (commands, snapshots): FIFO
    LATEST = "latest"  # only the newest matters (pose, grid, frames): ring of one
    EVENT = "event"  # rare, every one matters (control, status changes): FIFO


@dataclass(frozen=True)
class Topic:
    name: str
    message_type: Type[Message]
    rate: Rate
    doc: str
    # Sender (node) names whose messages the consumers that matter accept (empty: anyone). The
    # name is not an identity (access control is, docs/security.md); this guards against a second
    # mapper under another name or a replay fed into a live robot.
    senders: tuple[str, ...] = ()

    @property
    def type_name(self) -> str:
        return self.message_type.DESCRIPTOR.full_name


_TOPICS = [
    Topic("camera/rgbd", m.RgbdFrame, Rate.LATEST, "colour + uint16 depth (mm) + intrinsics, 15 Hz"),
    Topic("slam/pose", m.SlamPose, Rate.LATEST, "camera pose in the map frame, 2-D robot pose, rates"),
    Topic("slam/tracking", m.TrackingStatus, Rate.LATEST, "tracking state, inliers, reason"),
    Topic("perception/floor", m.FloorPlane, Rate.LATEST, "floor plane and camera->floor rotation"),
    Topic("perception/status", m.PerceptionStatus, Rate.LATEST, "mapping enabled/paused, timings"),
    Topic("perception/control", m.PerceptionControl, Rate.EVENT, "mapping pause/resume, floor init"),
    Topic("map/grid", Grid, Rate.LATEST, "log-odds occupancy grid (foxglove.Grid), every 1.5 s",
          senders=("perception", "replay")),
    Topic("plan/path", m.PlannedPath, Rate.LATEST, "planned path in the map frame, on replan"),
    Topic("cmd/auto", m.VelocityCommand, Rate.STREAM, "autonomy's velocity + yaw-rate, 15 Hz"),
    Topic("cmd/manual", m.VelocityCommand, Rate.STREAM, "joystick references"),
    Topic("cmd/estop", m.EStop, Rate.EVENT, "engage the latched emergency stop (anyone)"),
    Topic("cmd/estop/clear", m.EStop, Rate.EVENT, "release the e-stop (authorised identities only)"),
    Topic("cmd/motors", m.MotorCommand, Rate.STREAM, "references sent to the motors + arbiter mode",
          senders=("arbiter",)),
    Topic("robot/state", m.RobotState, Rate.LATEST, "motor board state (battery, balancing, wheel odometry)"),
    Topic("executive/tree", m.TreeSnapshot, Rate.STREAM, "tree snapshot every tick"),
    Topic("executive/status", m.MissionStatus, Rate.LATEST, "mission state, on change + 1 Hz"),
    Topic("executive/command", m.OperatorCommand, Rate.EVENT, "operator: pause/resume/abort/goal"),
    Topic("sim/truth", m.SimTruth, Rate.STREAM, "simulator ground truth and contacts"),
    Topic("clock", m.ClockTick, Rate.LATEST, "simulated or replayed time"),
    Topic("log", Log, Rate.STREAM, "human-readable log lines (foxglove.Log)"),
    Topic("diagnostics", m.NodeDiagnostics, Rate.STREAM, "each node's counters and clock skew, 1 Hz"),
]

TOPICS: dict[str, Topic] = {t.name: t for t in _TOPICS}


class UnknownTopicError(KeyError):
    def __init__(self, name: str) -> None:
        import difflib

        near = difflib.get_close_matches(name, TOPICS, n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        super().__init__(f"unknown topic '{name}'{hint}; known: {', '.join(TOPICS)}")

    def __str__(self) -> str:  # KeyError quotes its message otherwise
        return self.args[0]


def topic(name: str) -> Topic:
    try:
        return TOPICS[name]
    except KeyError:
        raise UnknownTopicError(name) from None


def key_expr(name: str, robot: str = DEFAULT_ROBOT) -> str:
    """Zenoh key of a topic: sk8o/<robot>/<name>."""
    return f"{KEY_PREFIX}/{robot}/{name}"


def split_key(key: str) -> tuple[str, str]:
    """(robot, topic name) of a Zenoh key; ValueError when it is not an sk8o key."""
    parts = str(key).split("/", 2)
    if len(parts) != 3 or parts[0] != KEY_PREFIX:
        raise ValueError(f"'{key}' is not an sk8o key (expected {KEY_PREFIX}/<robot>/<topic>)")
    return parts[1], parts[2]
