"""Lockstep simulation of a whole mission: sim -> perception -> executive -> arbiter -> sim.

Each 1/15 s step runs in a fixed order on the simulated clock: the simulator steps and renders, the
perception pipeline tracks and maps, the executive ticks, the arbiter turns `cmd/auto` into
`cmd/motors`, which the simulator applies on the next step. Every message is published on the bus
(so `sk8o topics`, `echo` and `view` see a live run) and recorded through a tap in publication
order, so a run is repeatable with a seed and its recording replays tick for tick.

A contact of the robot's footprint with an obstacle is a safety violation: at the first onset the
runner fails the mission with the obstacle's name, logs an ERROR, latches the arbiter's e-stop (the
motors get zero from then on) and ends the run ``CONTACT_STOP_S`` later, so the recording shows the stop.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, cast

import numpy as np
from foxglove_schemas_protobuf.Log_pb2 import Log

from bus import Bus, BusConfig, Node, SimClock
from bus.node import DIAGNOSTICS_PERIOD_S, Received
from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import D455_640x480, RgbdFrame, frame_to_msg
from common.clock import nanoseconds
from common.foxglove_channels import FoxgloveChannels
from common.recording import McapRecordingWriter
from common.recording_thread import BackgroundWriter
from common.run_metadata import rerun_metadata
from executive.inputs import InputCollector
from executive.mission import load_mission
from executive.mission.worlds import mission_world
from executive.node import ExecutivePublisher
from executive.runtime import Executive
from perception.core import PerceptionConfig
from perception.pipeline import PerceptionPipeline
from robot.arbiter import Arbiter
from sim.faults import RunFaults
from sim.node import SimCore, Truth, clock_tick, robot_state_msg, truth_to_msg
from sim.world import load_world
from skills.planning.kernels import implementation as planner_searches
from skills.safety_rules import AUDITED_TOPICS, SafetyAuditor

PERIOD_S = 1.0 / 15.0
CONTACT_STOP_S = 1.0  # the run goes on this long after the first contact, motors zero
S = m.MissionStatus


@dataclass(frozen=True)
class CameraCover:
    """The lens covered (black colour, no depth) from ``start_s`` for ``duration_s`` of sim time."""

    start_s: float
    duration_s: float

    def active(self, t_s: float, robot_xy: tuple[float, float] | None = None) -> bool:
        return self.start_s <= t_s < self.start_s + self.duration_s


@dataclass
class CameraCoverNear:
    """The lens covered for ``duration_s`` from the first time the robot (true pose, map frame) comes
    within ``radius_m`` of (``x_m``, ``y_m``): tracking lost at a place, not at a time."""

    x_m: float
    y_m: float
    radius_m: float
    duration_s: float
    start_s: float | None = None

    def active(self, t_s: float, robot_xy: tuple[float, float] | None = None) -> bool:
        if self.start_s is None and robot_xy is not None and \
                math.hypot(robot_xy[0] - self.x_m, robot_xy[1] - self.y_m) <= self.radius_m:
            self.start_s = t_s
        return self.start_s is not None and self.start_s <= t_s < self.start_s + self.duration_s


@dataclass
class ScenarioConfig:
    mission: str
    overrides: tuple[str, ...] = ()
    world: str | None = None
    seed: int = 0
    width: int = 640
    height: int = 480
    pose_source: str = "slam"
    record: str | None = None
    record_camera_every: int = 0  # record every n-th camera frame (0: none; frames are 1.5 MB each)
    foxglove: bool = True  # the recording also holds Foxglove's well-known messages (common/foxglove_channels)
    max_sim_s: float = 300.0
    realtime: bool = False
    covers: tuple[CameraCover | CameraCoverNear, ...] = ()
    integrate_every: int = 1
    grid_period_s: float = 1.5
    bus: BusConfig | None = None
    publish: bool = True  # also put every message on the Zenoh bus
    # Cores the lockstep chain may use: 2 extracts ORB levels, renders depth and maps beside the
    # serial chain; 1 runs everything on one thread. The run is the same either way.
    threads: int = 2
    # Called after each simulator step, before perception sees the frame: scenario events
    # (scenarios/events.py) change the world and inject faults (runner.faults) from here.
    step_hooks: tuple[Callable[["ScenarioRunner", Truth], None], ...] = ()


@dataclass
class Summary:
    mission: str
    world: str
    result: str
    reason: str
    success: bool
    sim_time_s: float
    wall_time_s: float
    speed_x_realtime: float
    path_length_m: float
    distance_to_goal_m: float
    time_tracking_lost_s: float
    time_rate_paused_s: float
    replans: int
    min_clearance_m: float
    contacts: int  # contact onsets of the footprint with an obstacle; any is a failure
    first_contact_s: float  # sim time of the first onset (nan: none)
    contact_time_s: float  # total time in contact
    contact_obstacle: str  # the first contact's obstacle, "box 'crate'" ("" when none)
    contact_xy: tuple[float, float] | None  # robot position at the first onset, map frame
    pose_source: str
    resolution: str
    recording: str | None = None
    picture: str | None = None
    safety_violations: list[str] = field(default_factory=list)
    faults: dict[str, int] = field(default_factory=dict)  # messages dropped and delayed per topic (sim/faults.py)

    @property
    def collisions(self) -> int:
        """The former name of ``contacts``."""
        return self.contacts

    def to_dict(self) -> dict:
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, float):
                d[k] = round(v, 3) if math.isfinite(v) else None
        return d


@dataclass(frozen=True)
class Contact:
    """The first contact of a run: when, with what, where (map frame)."""

    t_s: float
    obstacle: str
    x_m: float
    y_m: float

    def describe(self) -> str:
        return (f"contact with {self.obstacle or 'an obstacle'} at t={self.t_s:.2f} s "
                f"(x={self.x_m:.2f}, y={self.y_m:.2f} in the map frame)")


@dataclass
class History:
    """What the runner saw, step by step, for the summary and the picture."""

    truth_xy: list[tuple[float, float]] = field(default_factory=list)
    estimate_xy: list[tuple[float, float]] = field(default_factory=list)
    paths: list[np.ndarray] = field(default_factory=list)
    first_contact: Contact | None = None
    contact_time_s: float = 0.0


class ScenarioRunner:
    def __init__(self, config: ScenarioConfig, status: Callable[[str], None] | None = None) -> None:
        self.cfg = config
        self.status_cb = status
        self.mission = load_mission(config.mission, overrides=config.overrides)
        world_name = config.world or mission_world(self.mission) or "lab"
        self.world = load_world(world_name)
        intr = D455_640x480 if (config.width, config.height) == (640, 480) else \
            D455_640x480.scaled(config.width, config.height)
        self.clock = SimClock(0)
        self.sim = SimCore(self.world, intrinsics=intr, seed=config.seed, start_ns=0,
                           render_threads=config.threads)
        self.pipeline = self._new_pipeline()
        self.executive = Executive(self.mission, control_period_s=PERIOD_S)
        self.collector = InputCollector()
        self.arbiter = Arbiter()
        self.faults = RunFaults()
        self.last_status: m.MissionStatus | None = None  # the executive's latest, for step hooks
        # Called with (topic, message, sim time ns) for every message as it reaches the bus.
        self.listeners: list[Callable[[str, object, int], None]] = []
        self.history = History()
        self.auditor = SafetyAuditor()  # skills.safety_rules, fed every audited message as published
        self.bus = Bus(config.bus or BusConfig())
        self.nodes = {name: Node(name, self.bus, self.clock)
                      for name in ("sim", "perception", "executive", "arbiter")}
        self.writer: McapRecordingWriter | BackgroundWriter | None = None
        if config.record:
            writer = McapRecordingWriter(config.record, foxglove=FoxgloveChannels() if config.foxglove else None,
                                         metadata={
                **rerun_metadata(config.mission, config.overrides, PERIOD_S, planner_searches()),
                "world": self.world.name, "seed": str(config.seed), "pose_source": config.pose_source,
                "resolution": f"{config.width}x{config.height}", "robot": self.bus.robot})
            # With a second core the recording's compression and writes leave the serial chain.
            self.writer = BackgroundWriter(writer) if config.threads > 1 else writer
        for node in self.nodes.values():
            node.send_to_bus = config.publish
            if self.writer is not None:
                node.taps.append(self._record)
        self.exec_out = ExecutivePublisher(self.nodes["executive"])
        self._camera_pub = self.nodes["sim"].publisher("camera/rgbd")
        for topic in ("sim/truth", "robot/state", "log", "cmd/estop", "clock"):
            self.nodes["sim"].publisher(topic)
        if config.publish:  # `sk8o mission` reaches a sim as it reaches `sk8o run`
            self.nodes["executive"].subscribe("executive/command", self._on_command)

    def _new_pipeline(self) -> PerceptionPipeline:
        # Mapping runs beside the executive and the next render: nothing reads the grid before the
        # next map/grid message, which waits for it.
        return PerceptionPipeline(self.cfg.pose_source, PerceptionConfig(
            integrate_every=self.cfg.integrate_every, publish_period_s=self.cfg.grid_period_s),
            slam_config={"orb": {"threads": self.cfg.threads}}, integrate_beside=self.cfg.threads > 1)

    def _restart(self, node: str) -> None:
        """A node comes back as a new process would: everything it knew is gone."""
        if node == "perception":
            self.pipeline = self._new_pipeline()
        elif node == "executive":
            self.executive = Executive(self.mission, control_period_s=PERIOD_S)
            self.collector = InputCollector()
        elif node == "arbiter":
            self.arbiter = Arbiter()

    def publish_log(self, line: Log, now_ns: int) -> None:
        """A line on the bus's `log` from the simulation itself (a scenario event, a contact)."""
        self._publish("sim", "log", line, now_ns)

    def operator(self, command: m.OperatorCommand) -> None:
        """An operator command as `sk8o mission` sends it, delivered to the executive's next tick."""
        now = self.clock.now_ns()
        command.timestamp.FromNanoseconds(now)
        seq = self.nodes["sim"].publish("executive/command", command, now)
        self.collector.offer(Received("executive/command", command, now, seq, command.sender or "operator"))
        self._heard("executive/command", command, now)

    # --- plumbing ---------------------------------------------------------------------------------
    def _heard(self, topic: str, msg: object, now_ns: int) -> None:
        for listener in self.listeners:
            listener(topic, msg, now_ns)

    def _heard_now(self, topic: str, msg: object) -> None:
        self._heard(topic, msg, self.clock.now_ns())

    def _on_command(self, received: Received) -> None:
        """An operator command from the bus (a Zenoh thread): recorded as received, with its sender's
        stamp and sequence (taps only see what the runner publishes), then applied by the next tick.

        Lockstep runs without commands stay deterministic: nothing here runs unless one arrives.
        """
        if self.writer is not None:
            self.writer.write(received.topic, received.msg.SerializeToString(), self.clock.now_ns(),
                              received.stamp_ns, received.seq)
        self.collector.offer(received)

    def _record(self, topic: str, payload: bytes, stamp_ns: int, seq: int) -> None:
        if self.writer is not None:  # the tap is only installed with a writer
            self.writer.write(topic, payload, self.clock.now_ns(), stamp_ns, seq)

    def _publish(self, node: str, topic: str, msg, stamp_ns: int, to_executive: bool = False) -> None:
        """Send a node's message, through the faults of the run (dead, skewed, dropped, delayed)."""
        now = self.clock.now_ns()
        if not self.faults.alive(node):
            return
        skew = self.faults.skew_ns(node, now)
        if skew:  # never before the sim clock's zero: stamps (and MCAP's publish times) are unsigned
            msg = _skewed(msg, skew)
            stamp_ns = max(0, stamp_ns + skew)
        if self.faults.route(node, topic, msg, stamp_ns, to_executive, now):
            self._deliver(node, topic, msg, stamp_ns, to_executive)

    def _deliver(self, node: str, topic: str, msg, stamp_ns: int, to_executive: bool) -> None:
        now = self.clock.now_ns()
        seq = self.nodes[node].publish(topic, msg, stamp_ns)
        if topic in AUDITED_TOPICS:
            self.auditor.offer(topic, msg, now)
        if to_executive:
            self.collector.offer(Received(topic, msg, stamp_ns, seq, node))
        # What the arbiter hears of SLAM, as its bus node does (robot/arbiter.py ArbiterNode).
        if topic == "slam/pose":
            self.arbiter.on_pose(now, msg.timestamp.ToNanoseconds())
        elif topic == "slam/tracking":
            self.arbiter.on_tracking(now, msg.state in (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED))
        if self.listeners:
            self._heard(topic, msg, now)

    def _publish_clock(self) -> None:
        """The bus's time base for a recorder or viewer elsewhere (bus/bus_time.py), before anything
        stamped with it."""
        if self.cfg.publish:
            now = self.clock.now_ns()
            self._publish("sim", "clock", clock_tick(now, 1.0 if self.cfg.realtime else 0.0), now)

    def _camera(self, frame: RgbdFrame, frame_no: int, now_ns: int) -> None:
        """Every frame to whoever watches the bus (`sk8o view`, `sk8o record`), every n-th into the
        recording, and the recording's Foxglove previews of the others."""
        cfg = self.cfg
        recorded = bool(cfg.record_camera_every) and frame_no % cfg.record_camera_every == 0
        msg = None
        if recorded or (cfg.publish and self._camera_pub.matching()):
            msg = frame_to_msg(frame, source="sim")
            self._camera_pub.publish(msg, now_ns, tapped=recorded)
        writer = self.writer
        if not recorded and writer is not None and writer.foxglove is not None and writer.foxglove.camera_due(now_ns):
            writer.write_derived_only("camera/rgbd", msg or frame_to_msg(frame, source="sim"), now_ns, now_ns)

    def _on_contact(self, truth: Truth, contacts_before: int, violations: list[str]) -> int | None:
        """Record a contact onset; the first one fails the mission and stops the motors.

        Returns the sim time (ns) at which the run ends, when this was the first contact.
        """
        now = truth.stamp_ns
        t_s = now / 1e9
        x, y = truth.robot_map[:2]
        contact = Contact(t_s, truth.contact_obstacle, x, y)
        text = contact.describe()
        violations.append(f"t={t_s:.2f} s: footprint in contact with {contact.obstacle or 'an obstacle'} "
                          f"at x={x:.2f}, y={y:.2f} (map frame)")
        line = Log(level=Log.ERROR, message=text, name="sim")
        line.timestamp.FromNanoseconds(now)
        self._publish("sim", "log", line, now)
        if contacts_before > 0:
            return None
        self.history.first_contact = contact
        estop = m.EStop(engaged=True, reason=text, source="sim")
        estop.timestamp.FromNanoseconds(now)
        self._publish("sim", "cmd/estop", estop, now)
        self.arbiter.on_estop(True, text)
        if not self.executive.finished:
            self.executive.state = S.FAILED
            self.executive.reason = text
            final = self.executive.status(self.collector.take(now))
            self._publish("executive", "executive/status", final, now)
        return now + nanoseconds(CONTACT_STOP_S)

    # --- the loop ---------------------------------------------------------------------------------
    def run(self) -> Summary:
        cfg = self.cfg
        wall0 = time.perf_counter()
        motor = m.MotorCommand()
        next_grid_ns = int(cfg.grid_period_s * 1e9)
        next_diagnostics_ns = nanoseconds(DIAGNOSTICS_PERIOD_S)
        last_tracking_pub_ns = -10**18
        lost_s = paused_s = 0.0
        min_clearance = math.inf
        violations: list[str] = []
        tracking_ok = True
        max_steps = int(cfg.max_sim_s / PERIOD_S)
        covers = copy.deepcopy(cfg.covers)  # a cover that triggers at a place keeps that state per run
        frame_no = 0
        contacts = 0
        stop_ns: int | None = None  # set by the first contact: the run ends then
        self._publish_clock()
        for _ in range(max_steps):
            step_wall = time.perf_counter()
            frame, truth = self.sim.step(motor, PERIOD_S)
            now = truth.stamp_ns
            self.clock.set_ns(now)
            self._publish_clock()
            t_s = now / 1e9
            frame_no += 1
            for held in self.faults.due(now):  # delayed messages whose time has come
                self._deliver(held.node, held.topic, held.msg, held.stamp_ns, held.to_executive)
            for hook in cfg.step_hooks:
                hook(self, truth)
            for role in self.faults.take_restarted():
                self._restart(role)
            if any(c.active(t_s, truth.robot_map[:2]) for c in covers) or self.faults.covered(now):
                frame = RgbdFrame(np.zeros_like(frame.colour), np.zeros_like(frame.depth_mm),
                                  frame.intrinsics, frame.stamp_ns, frame.frame_index)
            self._camera(frame, frame_no, now)
            self._publish("sim", "sim/truth", truth_to_msg(truth), now)
            self._publish("sim", "robot/state", robot_state_msg(truth), now, True)
            self.history.truth_xy.append(truth.robot_map[:2])
            min_clearance = min(min_clearance, truth.min_clearance_m)
            if truth.in_collision:
                self.history.contact_time_s += PERIOD_S
            if truth.contacts > contacts:
                end_ns = self._on_contact(truth, contacts, violations)
                contacts = truth.contacts
                stop_ns = end_ns if stop_ns is None else stop_ns

            if self.faults.alive("perception"):
                out = self.pipeline.process(frame, truth.T_map_camera)
                if out.floor is not None:
                    self._publish("perception", "perception/floor", out.floor, now, True)
                tracking_ok = out.tracking.state in (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED)
                if out.pose is not None:
                    self._publish("perception", "slam/pose", out.pose, now, True)
                    self.history.estimate_xy.append((out.pose.robot.x_m, out.pose.robot.y_m))
                # Every frame yields a pose or a tracking status: the arbiter hears SLAM is alive.
                if out.tracking_changed or out.pose is None or now - last_tracking_pub_ns >= 1e9:
                    self._publish("perception", "slam/tracking", out.tracking, now, True)
                    last_tracking_pub_ns = now
                tracking = out.tracking
                if now >= next_grid_ns:
                    self._publish("perception", "map/grid", self.pipeline.core.grid_message(now), now, True)
                    self._publish("perception", "perception/status", self.pipeline.core.status_message(now), now,
                                  True)
            else:  # nothing of SLAM's or the map's reaches anyone: the arbiter's pose gate stops the robot
                tracking_ok = False
                tracking = _SILENT
            if now >= next_grid_ns:
                next_grid_ns += int(cfg.grid_period_s * 1e9)

            if self.faults.alive("executive"):
                result = self.executive.tick(self.collector.take(now))
                self.last_status = result.status
                self.exec_out.publish(result, heard=self._heard_now if self.listeners else None)
                self.auditor.offer("executive/status", result.status, now)
                for request in result.outputs.perception:
                    if self.faults.alive("perception"):
                        self.pipeline.control(request)
                for path in result.outputs.paths:
                    if path.ok:
                        self.history.paths.append(np.array([(p.x, p.y) for p in path.points]))
                frame_ns = result.command.frame_stamp.ToNanoseconds() if result.command.HasField("frame_stamp") \
                    else 0
                self.arbiter.on_auto(result.command, now, frame_ns)
            if self.faults.alive("arbiter"):
                o = self.arbiter.output(now)
                # robot.arbiter.Mode's values are MotorCommand.Mode's
                motor = m.MotorCommand(speed_mps=o.speed_mps, yaw_rate_rps=o.yaw_rate_rps,
                                       mode=cast("m.MotorCommand.Mode", int(o.mode)), reason=o.reason,
                                       limited=o.limited)
                motor.timestamp.FromNanoseconds(now)
                if o.frame_stamp_ns:
                    motor.frame_stamp.FromNanoseconds(o.frame_stamp_ns)
                self._publish("arbiter", "cmd/motors", motor, now)
            else:  # no cmd/motors: the motor board's watchdog holds the wheels at zero
                motor = m.MotorCommand()
            if now >= next_diagnostics_ns:  # each node's counters, 1 Hz of sim time, as live nodes do
                next_diagnostics_ns += nanoseconds(DIAGNOSTICS_PERIOD_S)
                for node in self.nodes.values():
                    node.publish_diagnostics()

            if not tracking_ok:
                lost_s += PERIOD_S
            if not self.pipeline.core.mapping_enabled:
                paused_s += PERIOD_S
            if self.status_cb is not None and self.last_status is not None:
                self.status_cb(self._status_line(t_s, self.last_status, tracking))
            if cfg.realtime:
                time.sleep(max(0.0, PERIOD_S - (time.perf_counter() - step_wall)))
            if stop_ns is not None and now >= stop_ns:
                break
            if self.executive.finished and stop_ns is None:
                break
        if not self.executive.finished:
            self.executive.state = S.FAILED
            self.executive.reason = f"sim time limit of {cfg.max_sim_s:.0f} s reached"
            final = self.executive.status(self.collector.take(self.clock.now_ns()))
            self._publish("executive", "executive/status", final, self.clock.now_ns())
        for node in self.nodes.values():  # the final counters, whenever the run ended
            node.publish_diagnostics()
        if isinstance(self.writer, BackgroundWriter):  # the run's time includes writing its recording
            self.writer.drain()
        wall = time.perf_counter() - wall0
        return self._summary(wall, lost_s, paused_s, min_clearance, violations + self.auditor.violations)

    def _status_line(self, t_s: float, status: m.MissionStatus, tracking: m.TrackingStatus) -> str:
        state = S.State.Name(status.state).lower()
        track = m.TrackingStatus.State.Name(tracking.state).lower()
        skill = status.active_skill or "-"
        dist = f"{status.distance_to_goal_m:5.2f} m" if status.HasField("goal") else "   -   "
        return f"t={t_s:6.1f} s  {state:<9} {skill[:40]:<40} goal {dist}  tracking {track}"

    def _summary(self, wall_s: float, lost_s: float, paused_s: float, min_clearance: float,
                 violations: list[str]) -> Summary:
        ex = self.executive
        xy = np.array(self.history.truth_xy) if self.history.truth_xy else np.zeros((1, 2))
        length = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0
        goal = ex.ctx.goal()
        dist = math.hypot(goal[0] - xy[-1, 0], goal[1] - xy[-1, 1]) if goal else math.nan
        sim_s = self.clock.now_ns() / 1e9
        first = self.history.first_contact
        s = Summary(mission=self.mission.name, world=self.world.name, result=S.State.Name(ex.state).lower(),
                    reason=ex.reason, success=ex.state == S.SUCCEEDED and self.sim.contacts == 0,
                    sim_time_s=sim_s, wall_time_s=wall_s,
                    speed_x_realtime=sim_s / wall_s if wall_s > 0 else math.inf, path_length_m=length,
                    distance_to_goal_m=dist, time_tracking_lost_s=lost_s, time_rate_paused_s=paused_s,
                    replans=ex.ctx.counters["replans"], min_clearance_m=min_clearance,
                    contacts=self.sim.contacts, first_contact_s=first.t_s if first else math.nan,
                    contact_time_s=self.history.contact_time_s, contact_obstacle=first.obstacle if first else "",
                    contact_xy=(round(first.x_m, 3), round(first.y_m, 3)) if first else None,
                    pose_source=self.cfg.pose_source, resolution=f"{self.cfg.width}x{self.cfg.height}",
                    recording=self.cfg.record, safety_violations=violations, faults=self.faults.counts())
        return s

    def close(self) -> None:
        if self.writer is not None:
            self.writer.finish()
        for node in self.nodes.values():
            node.close()
        self.bus.close()


_SILENT = m.TrackingStatus(state=m.TrackingStatus.LOST, reason="perception is not running")


def _skewed(msg, skew_ns: int):
    """A copy of ``msg`` whose ``timestamp`` is ``skew_ns`` off (a node whose clock is wrong)."""
    if not msg.DESCRIPTOR.fields_by_name.get("timestamp") or not msg.HasField("timestamp"):
        return msg
    out = type(msg)()
    out.CopyFrom(msg)
    out.timestamp.FromNanoseconds(max(0, msg.timestamp.ToNanoseconds() + skew_ns))
    return out


def run_scenario(config: ScenarioConfig, status: Callable[[str], None] | None = None) -> tuple[Summary, ScenarioRunner]:
    runner = ScenarioRunner(config, status)
    try:
        summary = runner.run()
    finally:
        runner.close()
    return summary, runner
