"""A scripted mission run written as a recording, in the order a live run writes it.

The executive is driven tick by tick on scripted inputs: a unicycle robot that follows the commands,
a known room grid published every 1.5 s, a floor plane answered one tick after it is asked for, and
optional incidents (camera covered -> tracking lost, a pitch-rate spike, an arbiter watchdog). It
gives tests and benchmarks realistic recordings without the simulator's renderer and SLAM.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.geometry import R_BODY_OPTICAL, make_transform, quaternion_from_rotation, rot_z
from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry, grid_to_msg
from common.received import Received
from common.recording import McapRecordingWriter
from common.run_metadata import rerun_metadata
from executive.inputs import InputCollector
from executive.mission import load_mission
from executive.runtime import Executive
from skills.planning.kernels import implementation as planner_searches

TICK_PERIOD_S = 1.0 / 15.0
GRID_PERIOD_S = 1.5
CAMERA_HEIGHT_M = 0.45
NS = 1_000_000_000


@dataclass(frozen=True)
class Interval:
    """A closed time interval in seconds from the start of the run."""

    start_s: float
    end_s: float

    def contains(self, t_s: float) -> bool:
        return self.start_s <= t_s <= self.end_s


@dataclass
class ScriptedScenario:
    """What happens around the executive during a scripted run."""

    mission_path: str
    overrides: Sequence[str] = ()
    max_duration_s: float = 60.0
    camera_covered: Interval | None = None  # tracking LOST, no pose
    pitch_spike: Interval | None = None  # pose reports a pitch rate above the rate guard's limit
    watchdog: Interval | None = None  # arbiter reports WATCHDOG zero
    camera_size: tuple[int, int] | None = None  # (width, height) of camera/rgbd frames, None: none
    start_ns: int = NS
    slam_drift_mps: float = 0.01  # slam/pose drifts sideways from the truth by this much per metre
    obstacle: tuple[float, float, float, float] | None = (0.3, 2.0, 1.6, 3.0)  # x0, y0, x1, y1
    on_tick: Callable[[int, McapRecordingWriter], None] | None = None  # after each tick's messages


@dataclass
class ScriptedResult:
    path: Path
    ticks: int
    duration_s: float
    final_state: str
    messages: int
    per_topic: dict[str, int] = field(default_factory=dict)


def room_grid(obstacle: tuple[float, float, float, float] | None) -> tuple[np.ndarray, GridGeometry]:
    """The thesis' 20 x 20 m grid at 10 cm: a known free room with walls and one box, unknown outside."""
    geometry = GridGeometry.centred(20.0, 20.0, 0.1)
    xs, ys = geometry.centre_of(*np.indices(geometry.shape))
    inside = (xs > -2.0) & (xs < 6.0) & (ys > -2.0) & (ys < 8.0)
    wall = inside & ((xs < -1.8) | (xs > 5.8) | (ys < -1.8) | (ys > 7.8))
    log_odds = np.zeros(geometry.shape, dtype=np.float32)
    log_odds[inside] = LOGODDS_MIN
    log_odds[wall] = LOGODDS_MAX
    if obstacle is not None:
        x0, y0, x1, y1 = obstacle
        log_odds[(xs >= x0) & (xs <= x1) & (ys >= y0) & (ys <= y1)] = LOGODDS_MAX
    return log_odds, geometry


def _camera_transform(x_m: float, y_m: float, yaw_rad: float) -> m.Transform:
    T_map_camera = make_transform(rot_z(yaw_rad) @ R_BODY_OPTICAL, (x_m, y_m, CAMERA_HEIGHT_M))
    qx, qy, qz, qw = quaternion_from_rotation(T_map_camera[:3, :3])
    tf = m.Transform()
    tf.translation.x, tf.translation.y, tf.translation.z = T_map_camera[:3, 3]
    tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w = qx, qy, qz, qw
    return tf


class _Writer:
    """Per-topic sequence numbers and the writer; ``log`` keeps log times strictly in call order."""

    def __init__(self, writer: McapRecordingWriter) -> None:
        self.writer = writer
        self.seq: dict[str, int] = {}
        self._last_log_ns = -1

    def write(self, topic: str, msg, stamp_ns: int) -> Received:
        seq = self.seq.get(topic, 0) + 1
        self.seq[topic] = seq
        log_ns = max(int(stamp_ns), self._last_log_ns + 1)
        self._last_log_ns = log_ns
        self.writer.write(topic, msg.SerializeToString(), log_ns, int(stamp_ns), seq)
        return Received(topic, msg, int(stamp_ns), seq, "scripted")


def record_scripted_mission(path: str | Path, scenario: ScriptedScenario) -> ScriptedResult:
    """Run the scenario's mission to its end (or max_duration_s) and write every message to ``path``."""
    mission = load_mission(scenario.mission_path, scenario.overrides)
    executive = Executive(mission, TICK_PERIOD_S)
    collector = InputCollector()
    log_odds, geometry = room_grid(scenario.obstacle)
    metadata = {**rerun_metadata(scenario.mission_path, scenario.overrides, TICK_PERIOD_S, planner_searches()),
                "robot": "sk8o", "source": "scripted"}
    x_m = y_m = yaw_rad = 0.0
    travelled_m = 0.0
    speed_mps = yaw_rate_rps = 0.0
    floor_requested_ns: int | None = None
    floor_sent = False
    last_grid_s = -math.inf
    last_tracking: tuple[int, str] | None = None
    last_tracking_s = -math.inf
    last_status_s = -math.inf
    rng = np.random.default_rng(0)
    max_ticks = int(scenario.max_duration_s / TICK_PERIOD_S)
    tick = 0
    with McapRecordingWriter(path, metadata=metadata) as writer:
        out = _Writer(writer)
        for tick in range(1, max_ticks + 1):
            t_s = tick * TICK_PERIOD_S
            now_ns = scenario.start_ns + int(round(t_s * NS))
            capture_ns = now_ns - 20_000_000
            # The robot moved under the previous tick's command.
            yaw_rad = math.atan2(math.sin(yaw_rad + yaw_rate_rps * TICK_PERIOD_S),
                                 math.cos(yaw_rad + yaw_rate_rps * TICK_PERIOD_S))
            x_m += speed_mps * math.cos(yaw_rad) * TICK_PERIOD_S
            y_m += speed_mps * math.sin(yaw_rad) * TICK_PERIOD_S
            travelled_m += abs(speed_mps) * TICK_PERIOD_S
            truth = m.SimTruth(world="scripted_room", step=tick, speed_mps=speed_mps,
                               yaw_rate_rps=yaw_rate_rps)
            truth.timestamp.FromNanoseconds(capture_ns)
            for p in (truth.robot_world, truth.robot_map):
                p.x_m, p.y_m, p.yaw_rad = x_m, y_m, yaw_rad
            truth.t_map_camera.CopyFrom(_camera_transform(x_m, y_m, yaw_rad))
            truth.t_world_camera.CopyFrom(truth.t_map_camera)
            out.write("sim/truth", truth, capture_ns)
            covered = scenario.camera_covered is not None and scenario.camera_covered.contains(t_s)
            if scenario.camera_size is not None:
                out.write("camera/rgbd", _camera_frame(scenario.camera_size, tick, capture_ns, covered, rng),
                          capture_ns + 1_000_000)
            if not covered:
                drift = scenario.slam_drift_mps * travelled_m
                sx, sy = x_m - drift * math.sin(yaw_rad), y_m + drift * math.cos(yaw_rad)
                pose = m.SlamPose(frame_id="map", yaw_rad=yaw_rad, yaw_rate_rps=yaw_rate_rps, source="slam")
                pose.timestamp.FromNanoseconds(capture_ns)
                pose.robot.x_m, pose.robot.y_m, pose.robot.yaw_rad = sx, sy, yaw_rad
                pose.t_map_camera.CopyFrom(_camera_transform(sx, sy, yaw_rad))
                if scenario.pitch_spike is not None and scenario.pitch_spike.contains(t_s):
                    pose.pitch_rate_rps = math.radians(40.0)
                collector.offer(out.write("slam/pose", pose, capture_ns + 5_000_000))
            state = (m.TrackingStatus.LOST, "camera covered") if covered else (m.TrackingStatus.OK, "")
            if state != last_tracking or t_s - last_tracking_s >= 1.0:
                tracking = m.TrackingStatus(state=state[0], reason=state[1], inliers=0 if covered else 600,
                                            backend="scripted")
                tracking.timestamp.FromNanoseconds(capture_ns)
                collector.offer(out.write("slam/tracking", tracking, capture_ns + 6_000_000))
                last_tracking, last_tracking_s = state, t_s
            if floor_requested_ns is not None and not floor_sent:
                floor = m.FloorPlane(valid=True, camera_height_m=CAMERA_HEIGHT_M, method="scripted")
                floor.timestamp.FromNanoseconds(capture_ns)
                floor.normal_camera.y = -1.0
                floor.r_floor_camera.w = 1.0
                collector.offer(out.write("perception/floor", floor, capture_ns + 7_000_000))
                floor_sent = True
            if t_s - last_grid_s >= GRID_PERIOD_S:
                grid = grid_to_msg(log_odds, geometry, capture_ns)
                collector.offer(out.write("map/grid", grid, capture_ns + 8_000_000))
                last_grid_s = t_s
            result = executive.tick(collector.take(now_ns))
            stamp = now_ns + 2_000_000
            out.write("executive/tree", result.snapshot, stamp)
            out.write("cmd/auto", result.command, stamp)
            for path_msg in result.outputs.paths:
                out.write("plan/path", path_msg, stamp)
            for control in result.outputs.perception:
                out.write("perception/control", control, stamp)
                if control.action == m.PerceptionControl.INIT_FLOOR:
                    floor_requested_ns = now_ns
            if result.status_changed or t_s - last_status_s >= 1.0:
                out.write("executive/status", result.status, stamp)
                last_status_s = t_s
            watchdog = scenario.watchdog is not None and scenario.watchdog.contains(t_s)
            speed_mps, yaw_rate_rps = ((0.0, 0.0) if watchdog
                                       else (result.command.speed_mps, result.command.yaw_rate_rps))
            motors = m.MotorCommand(speed_mps=speed_mps, yaw_rate_rps=yaw_rate_rps,
                                    mode=m.MotorCommand.WATCHDOG if watchdog else m.MotorCommand.AUTO,
                                    reason="no auto command for 0.3 s" if watchdog else "autonomy")
            motors.timestamp.FromNanoseconds(stamp)
            out.write("cmd/motors", motors, stamp + 1_000_000)
            if scenario.on_tick is not None:
                scenario.on_tick(tick, writer)
            if executive.finished:
                break
        messages, per_topic = writer.messages, dict(writer.per_topic)
    return ScriptedResult(Path(path), tick, tick * TICK_PERIOD_S,
                          m.MissionStatus.State.Name(executive.state), messages, per_topic)


def _camera_frame(size: tuple[int, int], index: int, stamp_ns: int, covered: bool,
                  rng: np.random.Generator) -> m.RgbdFrame:
    """A small noisy frame (dark when the camera is covered): payload for topic and size checks."""
    width, height = size
    msg = m.RgbdFrame(frame_id="camera", frame_index=index, source="scripted", depth_scale_m=0.001)
    msg.timestamp.FromNanoseconds(stamp_ns)
    msg.intrinsics.width, msg.intrinsics.height = width, height
    msg.intrinsics.fx = msg.intrinsics.fy = 387.045 * width / 640.0
    msg.intrinsics.cx, msg.intrinsics.cy = width / 2.0, height / 2.0
    # Smooth shading with a little noise: about as compressible as a real room's frames.
    shade = (np.arange(width)[None, :] + np.arange(height)[:, None] + 3 * index) % 200
    noise = rng.integers(0, 6, (height, width), dtype=np.int64)
    grey = np.zeros((height, width), np.uint8) + 10 if covered else (30 + shade + noise).astype(np.uint8)
    msg.colour_rgb8 = np.repeat(grey[:, :, None], 3, axis=2).tobytes()
    depth = np.zeros((height, width), "<u2") if covered else (1500 + 4 * shade).astype("<u2")
    msg.depth_u16 = depth.tobytes()
    return msg
