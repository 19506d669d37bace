"""A mission on the robot's own process topology, in simulation, in real time, with a summary.

`sk8o sim MISSION --processes` runs this: every node in its own process (robot/topology.py), the
simulator as camera and LCM motor board, a recorder writing every topic but the camera frames. While
it runs the launcher watches the mission status, the motor commands and the simulator's truth (a
contact e-stops the robot and fails the run, as in lockstep). Afterwards the summary is read from the
recording: the same result, contact, clearance and safety as lockstep `sk8o sim`, and the figures only
this mode has - frame -> motor latency, frames SLAM and perception skipped, executive tick overruns,
CPU per process, start-up time.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from bus import Bus, BusConfig, Node
from bus.config import free_tcp_endpoint
from bus.wait import Liveliness, wait_for_subscriber
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.lcm_link import private_lcm_url
from bus_schemas.registry import TOPICS
from common.received import Received
from common.recording import RecordingError, read_messages
from robot.topology import ROLES, Launcher, SimulatedRobot
from skills.safety_rules import AUDITED_TOPICS, SafetyAuditor

TERMINAL = (m.MissionStatus.SUCCEEDED, m.MissionStatus.FAILED, m.MissionStatus.ABORTED)
RECORDED_TOPICS = tuple(t for t in TOPICS if t != "camera/rgbd")  # frames: 0.3-1.2 MB each at 15 Hz
CONTACT_STOP_S = 1.0  # after a contact, record this long (the e-stop, the stop) before ending


@dataclass
class DistributedConfig:
    mission: Path
    record: Path
    overrides: tuple[str, ...] = ()
    world: str = "lab"
    seed: int = 0
    width: int = 640
    height: int = 480
    max_time_s: float = 300.0
    start_order: tuple[str, ...] = ROLES
    lcm_url: str = ""  # default: a private multicast port, so two runs never drive each other's robot
    logdir: Path | None = None  # default: next to the recording


@dataclass
class ProcessFigures:
    role: str
    cpu_s: float
    wall_s: float
    restarts: int

    @property
    def cpu_percent(self) -> float:
        return 100.0 * self.cpu_s / self.wall_s if self.wall_s > 0 else 0.0


@dataclass
class DistributedSummary:
    mission: str
    world: str
    result: str
    reason: str
    success: bool
    time_s: float
    path_length_m: float
    distance_to_goal_m: float
    replans: int
    min_clearance_m: float
    contacts: int
    contact_obstacle: str
    safety_violations: list[str]
    resolution: str
    latency_ms: dict[str, float]  # p50, p99, max over the camera frames that reached the motors
    latency_samples: int
    frames_published: int
    # Per consumer (slam, perception): frames between two it processed that it never processed
    # (superseded in its newest-only input, or lost on the way).
    frames_skipped: dict[str, int]
    tick_overruns: int
    startup_s: float  # launch -> first moving AUTO motor command (nan: never)
    first_command_s: float  # launch -> first cmd/motors of any kind
    processes: list[ProcessFigures] = field(default_factory=list)
    recording: str = ""
    logs: str = ""

    @property
    def dropped_percent(self) -> float:
        """Frames the slower of SLAM and perception never processed, over the frames published."""
        if self.frames_published <= 0:
            return 0.0
        worst = max((self.frames_skipped.get(r, 0) for r in ("slam", "perception")), default=0)
        return 100.0 * worst / self.frames_published

    def to_dict(self) -> dict:
        d = asdict(self)
        d["dropped_percent"] = self.dropped_percent
        for p, fig in zip(d["processes"], self.processes, strict=True):
            p["cpu_percent"] = fig.cpu_percent
        return _finite(d)


def _finite(value):
    if isinstance(value, float):
        return round(value, 4) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


class Watch:
    """What the launcher sees live: the mission's end, the first motor commands, contacts."""

    def __init__(self, node: Node, t0_mono: float, on_contact: Callable[[m.SimTruth], None]) -> None:
        self.t0 = t0_mono
        self.done = threading.Event()
        self.final: m.MissionStatus | None = None
        self.first_command_s = math.nan
        self.startup_s = math.nan
        self.last_moving_mono = 0.0
        self.contacts = 0
        self._on_contact = on_contact
        node.subscribe("executive/status", self._status)
        node.subscribe("cmd/motors", self._motors)
        node.subscribe("sim/truth", self._truth)

    def _status(self, r: Received) -> None:
        if r.sender == "executive" and r.msg.state in TERMINAL and self.final is None:
            self.final = r.msg
            self.done.set()

    def _motors(self, r: Received) -> None:
        if r.sender != "arbiter":
            return
        now = time.monotonic()
        if math.isnan(self.first_command_s):
            self.first_command_s = now - self.t0
        moving = r.msg.speed_mps != 0.0 or r.msg.yaw_rate_rps != 0.0
        if moving:
            self.last_moving_mono = now
            if math.isnan(self.startup_s) and r.msg.mode == m.MotorCommand.AUTO:
                self.startup_s = now - self.t0

    def _truth(self, r: Received) -> None:
        if r.msg.collisions > self.contacts:
            first = self.contacts == 0
            self.contacts = r.msg.collisions
            if first:
                self._on_contact(r.msg)

    def moving(self, within_s: float = 0.15) -> bool:
        return time.monotonic() - self.last_moving_mono < within_s


class DistributedRun:
    """One run: ``start()``, then ``wait()``, then ``finish()`` for the summary (or use ``run()``).

    Tests and benchmarks reach the processes through ``launcher`` (kill, restart) while it runs.
    """

    def __init__(self, config: DistributedConfig, status: Callable[[str], None] | None = None) -> None:
        self.cfg = config
        self.status = status
        self.endpoint = free_tcp_endpoint()
        self.lcm_url = config.lcm_url or private_lcm_url()  # ttl=0: never off this machine
        self.logdir = config.logdir or config.record.with_suffix(".logs")
        self.topology = SimulatedRobot(
            mission=config.mission, overrides=config.overrides, world=config.world, seed=config.seed,
            width=config.width, height=config.height, lcm_url=self.lcm_url, record=config.record,
            record_topics=RECORDED_TOPICS, router=True, endpoint=self.endpoint)
        # The processes meet at a router of their own on a free loopback port: a run never joins
        # another stack on this machine, and the router stands where it would between two machines.
        self.bus: Bus | None = None  # opened once the router listens
        self.live: Liveliness | None = None
        self.launcher = Launcher(self.topology.roles(), self.logdir)
        self.node: Node | None = None
        self.watch: Watch | None = None
        self.t0 = time.monotonic()
        self.contact_msg: m.SimTruth | None = None
        self._contact_mono: float | None = None

    # --- running ------------------------------------------------------------------------------
    def start(self) -> None:
        self.t0 = time.monotonic()
        self.launcher.start("router")
        self.bus = Bus(BusConfig.isolated(connect=self.endpoint, mode="client"))
        self.live = Liveliness(self.bus)
        self.launcher.live = self.live
        self.node = Node("launcher", self.bus)
        self.watch = Watch(self.node, self.t0, self._on_contact)
        self.node.publisher("cmd/estop")
        self.launcher.start("recorder")
        if not wait_for_subscriber(self.bus, "launcher/probe", 30.0):
            raise RuntimeError("the recorder never subscribed")
        self.launcher.start_all([r for r in self.cfg.start_order if r not in ("router", "recorder")])

    def _on_contact(self, truth: m.SimTruth) -> None:
        """Contact is a failure: stop the robot as lockstep does (e-stop), end the run shortly after."""
        self.contact_msg = truth
        self._contact_mono = time.monotonic()
        text = f"contact with {truth.contact_obstacle or 'an obstacle'}"
        estop = m.EStop(engaged=True, reason=text, source="sim")
        assert self.node is not None
        self.node.publish("cmd/estop", estop)

    def wait(self) -> None:
        """Until the mission ends, a contact has been recorded, or the time limit."""
        assert self.watch is not None
        deadline = self.t0 + self.cfg.max_time_s
        while not self.watch.done.wait(0.25):
            if self._contact_mono is not None and time.monotonic() > self._contact_mono + CONTACT_STOP_S:
                break
            if time.monotonic() > deadline:
                break
            self.launcher.sample_cpu()
            if self.status is not None:
                self.status(self._status_line())

    def _status_line(self) -> str:
        up = sum(p.alive() for p in self.launcher.procs.values())
        moving = "moving" if self.watch is not None and self.watch.moving() else "still"
        return f"t={time.monotonic() - self.t0:6.1f} s  {up}/{len(self.launcher.procs)} processes up  robot {moving}"

    def finish(self) -> DistributedSummary:
        """Stop every process in order and read the summary from the recording."""
        self.launcher.sample_cpu()
        elapsed = time.monotonic() - self.t0
        self.launcher.stop_all()
        self.close()
        return summarise(self, elapsed)

    def close(self) -> None:
        for thing in (self.node, self.live):
            if thing is not None:
                try:
                    thing.close()
                except Exception:  # noqa: BLE001 - closing anyway
                    pass
        self.node = self.live = None
        if self.bus is not None and not self.bus._closed:
            self.bus.close()
        self.launcher.kill_all()

    def run(self) -> DistributedSummary:
        try:
            self.start()
            self.wait()
            return self.finish()
        except BaseException:
            self.close()
            raise


# --- the summary, from the recording ---------------------------------------------------------------


def summarise(run: DistributedRun, elapsed_s: float) -> DistributedSummary:
    cfg = run.cfg
    auditor = SafetyAuditor()
    final: m.MissionStatus | None = None
    last_status: m.MissionStatus | None = None
    truth_xy: list[tuple[float, float]] = []
    min_clearance = math.inf
    contacts = 0
    obstacle = ""
    latencies: list[float] = []
    seen_frames: set[int] = set()
    diagnostics: dict[str, m.NodeDiagnostics] = {}
    try:
        for rec in read_messages(cfg.record):
            try:
                msg = rec.decode()
            except RecordingError:
                continue
            if rec.topic in AUDITED_TOPICS:
                auditor.offer(rec.topic, msg, rec.log_time_ns)
            if rec.topic == "executive/status":
                last_status = msg
                if msg.state in TERMINAL and final is None:
                    final = msg
            elif rec.topic == "sim/truth":
                truth_xy.append((msg.robot_map.x_m, msg.robot_map.y_m))
                min_clearance = min(min_clearance, msg.min_clearance_m)
                if msg.collisions > contacts:
                    obstacle = obstacle or msg.contact_obstacle
                    contacts = msg.collisions
            elif rec.topic == "cmd/motors" and msg.HasField("frame_stamp"):
                frame_ns = msg.frame_stamp.ToNanoseconds()
                if frame_ns not in seen_frames:  # the first command computed from this frame
                    seen_frames.add(frame_ns)
                    latencies.append((msg.timestamp.ToNanoseconds() - frame_ns) / 1e6)
            elif rec.topic == "diagnostics":
                diagnostics[msg.node] = msg
    except RecordingError as exc:
        raise RuntimeError(f"cannot read the run's recording: {exc}") from exc
    status = final or last_status
    if run.contact_msg is not None:
        result, reason = "failed", f"contact with {run.contact_msg.contact_obstacle or 'an obstacle'}"
    elif final is not None:
        result, reason = m.MissionStatus.State.Name(final.state).lower(), final.reason
    else:
        result, reason = "failed", f"no mission result within {cfg.max_time_s:.0f} s"
    xy = np.array(truth_xy) if truth_xy else np.zeros((1, 2))
    length = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0
    published = _counter(diagnostics.get("sim"), "camera/rgbd", "published")
    skipped = {r: _counter(diagnostics.get(r), "camera/rgbd", "skipped") for r in ("slam", "perception")}
    lat = np.array(latencies) if latencies else np.array([math.nan])
    processes = []
    for name in run.launcher.roles:
        instances = [p for p in run.launcher.history if p.role.name == name]
        processes.append(ProcessFigures(name, sum(p.cpu_s for p in instances), sum(p.wall_s for p in instances),
                                        len(instances) - 1))
    watch = run.watch
    violations = list(auditor.violations)
    hit = run.contact_msg
    if hit is not None:
        violations.insert(0, f"footprint in contact with {hit.contact_obstacle or 'an obstacle'} at "
                             f"x={hit.robot_map.x_m:.2f}, y={hit.robot_map.y_m:.2f} (map frame)")
    return DistributedSummary(
        mission=status.mission if status is not None else cfg.mission.stem, world=cfg.world, result=result,
        reason=reason, success=result == "succeeded" and contacts == 0, time_s=elapsed_s, path_length_m=length,
        distance_to_goal_m=status.distance_to_goal_m if status is not None and status.HasField("goal") else math.nan,
        replans=status.replans if status is not None else 0, min_clearance_m=min_clearance, contacts=contacts,
        contact_obstacle=obstacle, safety_violations=violations, resolution=f"{cfg.width}x{cfg.height}",
        latency_ms={"p50": float(np.percentile(lat, 50)), "p99": float(np.percentile(lat, 99)),
                    "max": float(np.max(lat))},
        latency_samples=len(latencies), frames_published=published, frames_skipped=skipped,
        tick_overruns=int(diagnostics["executive"].tick_overruns) if "executive" in diagnostics else 0,
        startup_s=watch.startup_s if watch else math.nan,
        first_command_s=watch.first_command_s if watch else math.nan,
        processes=processes, recording=str(cfg.record), logs=str(run.logdir))


def _counter(diag: m.NodeDiagnostics | None, topic: str, name: str) -> int:
    if diag is None:
        return 0
    for t in diag.topics:
        if t.topic == topic:
            return int(getattr(t, name))
    return 0


__all__ = ["DistributedConfig", "DistributedRun", "DistributedSummary", "RECORDED_TOPICS", "TERMINAL"]
