"""The simulator as a process: motor references in, RGB-D frames and ground truth out.

:class:`SimCore` is the whole simulator as a pure step function (dynamics, contacts, render),
used directly by tests, benchmarks and an in-process lockstep runner. :class:`SimNode` is the thin
bus adapter: it subscribes ``cmd/motors`` (the references the arbiter sent, as the motor board
would receive them) and publishes ``camera/rgbd``, ``sim/truth``, ``robot/state`` (what the motor
board would report, with the wheels' measured motion) and ``clock`` on the sim clock.

Two modes:
- ``realtime``: steps every 1/15 s of the node's clock (a wall clock live);
- ``lockstep``: owns a :class:`common.clock.SimClock`, steps as fast as the consumers allow: after
  publishing a frame it waits until a ``cmd/motors`` stamped at or after that frame arrives (the
  loop perception -> executive -> arbiter has handled it), or a timeout, then advances the clock.
"""

from __future__ import annotations

import logging
import math
import threading
from dataclasses import dataclass
from typing import Any, Literal, overload

import numpy as np

from bus.node import Bus, Node, Received
from common.camera import D455_640x480, Intrinsics, RgbdFrame, frame_to_msg
from common.clock import Clock, SimClock, WallClock, nanoseconds
from common.geometry import fill_transform, invert_transform
from sim import edits
from sim.actors import Actor
from sim.collision import nearest_obstacle
from sim.dynamics import RobotState, Sk8oDynamics
from sim.motor_board import LcmMotorBoard
from sim.render import Renderer
from sim.robot import RobotParams
from sim.world import Box, Cylinder, World

log = logging.getLogger("sk8o.sim")

MODES = ("realtime", "lockstep")
MAX_REALTIME_STEP_S = 0.5  # after a long stall the robot does not jump; it just resumes
CONTACT_RELEASE_M = 0.02  # clearance beyond the footprint that ends a contact
# The motor board's wheel odometry: relative noise of the measured speed and yaw rate (a stalled
# wheel reads exactly zero), and what it reports besides.
ODOMETRY_NOISE_FRACTION = 0.01
SIM_BATTERY_V = 25.2


@dataclass(frozen=True)
class TruthObject:
    """A person, or a box or cylinder the run's starting world does not have, where it is (map frame).

    What a recording needs to show what the robot was reacting to: the static world is the map, these
    are the things that came, went or walked about.
    """

    name: str
    kind: str  # "person", "box" or "cylinder" (sim.edits.KINDS)
    pose_map: tuple[float, float, float]  # centre x_m, y_m; yaw_rad turns a box, 0 for round things
    height_m: float
    z_min_m: float = 0.0
    radius_m: float = 0.0  # person, cylinder
    size_xy_m: tuple[float, float] = (0.0, 0.0)  # box, along its own axes


@dataclass(frozen=True)
class Truth:
    """Ground truth after one step (world and map frame), the contact record and the wheel odometry.

    ``measured_*`` is what the balancing controller measures from the wheels: their speed, which
    differs from the ground speed by the slip, with a little noise; zero while the robot pushes
    against an obstacle (the wheels stall).
    """

    stamp_ns: int
    step: int
    world: str
    state: RobotState
    T_world_camera: np.ndarray
    T_map_camera: np.ndarray
    robot_world: tuple[float, float, float]  # x_m, y_m, yaw_rad
    robot_map: tuple[float, float, float]
    in_collision: bool
    contacts: int  # contact onsets so far
    min_clearance_m: float
    contact_obstacle: str = ""  # "box 'crate'" while in contact, else empty
    measured_speed_mps: float = 0.0
    measured_yaw_rate_rps: float = 0.0
    objects: tuple[TruthObject, ...] = ()  # people, and boxes/cylinders added or moved since the start


def _command(motor_cmd: Any) -> tuple[float, float]:
    """(speed_mps, yaw_rate_rps) from a MotorCommand-like object, a pair, or None (zero)."""
    if motor_cmd is None:
        return 0.0, 0.0
    if hasattr(motor_cmd, "speed_mps"):
        return float(motor_cmd.speed_mps), float(motor_cmd.yaw_rate_rps)
    speed, yaw_rate = motor_cmd
    return float(speed), float(yaw_rate)


class SimCore:
    """Dynamics + contacts + wheel odometry + rendering as one deterministic step.

    The world may change during a run (:meth:`add_box`, :meth:`add_cylinder`, :meth:`add_actor`,
    :meth:`move_object`, :meth:`remove_object`, all in the world frame): ``world`` is always the current
    World, and the next step collides with it and renders it; ``initial_world`` is the one the run
    started with, so the truth can say what changed (:attr:`Truth.objects`). Actors are placed at each
    step's sim time (:attr:`time_s`, seconds since ``start_ns``) before the contact check and the render.
    """

    def __init__(self, world: World, params: RobotParams | None = None,
                 intrinsics: Intrinsics = D455_640x480, seed: int = 0, start_ns: int = 0,
                 render_threads: int = 2) -> None:
        self.world = world
        self.initial_world = world
        self.params = params or RobotParams()
        self.intrinsics = intrinsics
        self.renderer = Renderer(world, intrinsics, seed=seed, t_s=0.0, threads=render_threads)
        self.dynamics = Sk8oDynamics(self.params, world.start_pose, seed=seed)
        self.T_map_world = invert_transform(world.T_world_map())
        self.start_ns = int(start_ns)
        self.stamp_ns = int(start_ns)
        self.steps = 0
        self.contacts = 0
        self.in_collision = False
        self.contact_obstacle = ""
        # Its own stream: the odometry noise leaves the trajectory of a seed unchanged.
        self._odometry_rng = np.random.default_rng([int(seed), 0x0D0])
        self._measured = (0.0, 0.0)
        self._placed: tuple[World, tuple[TruthObject, ...]] = (world, ())  # world -> its placed objects

    @overload
    def step(self, motor_cmd: Any, dt_s: float, render: Literal[True] = ...,
             stamp_ns: int | None = ...) -> tuple[RgbdFrame, Truth]: ...
    @overload
    def step(self, motor_cmd: Any, dt_s: float, render: bool = ...,
             stamp_ns: int | None = ...) -> tuple[RgbdFrame | None, Truth]: ...

    def step(self, motor_cmd: Any, dt_s: float, render: bool = True,
             stamp_ns: int | None = None) -> tuple[RgbdFrame | None, Truth]:
        """Hold ``motor_cmd`` for ``dt_s``, stop at obstacles, then render the new view.

        The new time is the old one plus ``dt_s``, or ``stamp_ns`` when given (a live clock); actors are
        where they are at that time. A step that would end in contact is undone unless it leaves more
        clearance than standing still would (an actor walked into the robot, or a box appeared on it:
        the robot may back out, it cannot push in).
        """
        speed, yaw_rate = _command(motor_cmd)
        stamp = int(stamp_ns) if stamp_ns is not None else self.stamp_ns + nanoseconds(dt_s)
        t_s = self._time_s(stamp)
        body_h = self.params.body_height_m
        before = self.dynamics.state
        state = self.dynamics.step(speed, yaw_rate, dt_s)
        touched = nearest_obstacle(self.world, state.x, state.y, body_h, t_s)
        hit = touched.clearance_m < self.params.radius_m
        if hit and touched.clearance_m <= nearest_obstacle(self.world, before.x, before.y, body_h, t_s).clearance_m:
            self.dynamics.block(before.x, before.y)
        if hit and not self.in_collision:
            self.contacts += 1
            log.info("contact %d with %s at (%.2f, %.2f) in the world frame", self.contacts, touched.label,
                     state.x, state.y)
        # Contact lasts until the robot has backed away a little, so pushing against an obstacle
        # (blocked, creeping forward, blocked again) counts as one contact.
        if hit:
            self.in_collision = True
            self.contact_obstacle = touched.label
        elif self.in_collision:
            after = self.dynamics.state
            near = nearest_obstacle(self.world, after.x, after.y, body_h, t_s)
            self.in_collision = near.clearance_m < self.params.radius_m + CONTACT_RELEASE_M
            if not self.in_collision:
                self.contact_obstacle = ""
        self._measured = self._measure_wheels()
        self.steps += 1
        self.stamp_ns = stamp
        frame = self.render() if render else None
        return frame, self.truth()

    @property
    def time_s(self) -> float:
        """Sim time of the current step: seconds since ``start_ns`` (what actors' ``start_s`` counts in)."""
        return self._time_s(self.stamp_ns)

    def _time_s(self, stamp_ns: int) -> float:
        return (stamp_ns - self.start_ns) * 1e-9

    # --- a world that changes ------------------------------------------------------------------------

    def add_box(self, box: Box) -> None:
        """Put ``box`` (world frame, a name no other object has) into the world from the next step."""
        self.world = edits.with_box(self.world, box)

    def add_cylinder(self, cylinder: Cylinder) -> None:
        """Put ``cylinder`` (world frame, a new name) into the world from the next step."""
        self.world = edits.with_cylinder(self.world, cylinder)

    def add_actor(self, actor: Actor) -> None:
        """Let ``actor`` walk from the next step (its ``start_s`` is in :attr:`time_s`; a contact with
        it is "person '<name>'")."""
        self.world = edits.with_actor(self.world, actor)

    def move_object(self, name: str, xy: tuple[float, float], yaw_deg: float | None = None) -> None:
        """Centre box or cylinder ``name`` at ``xy`` (world frame; a box turned to ``yaw_deg`` when given),
        or stop actor ``name`` and have it stand at ``xy``; from the next step. Unknown name: KeyError."""
        self.world = edits.moved(self.world, name, xy, yaw_deg)

    def remove_object(self, name: str) -> None:
        """Take the wall, box, cylinder or actor ``name`` out of the world from the next step.
        Unknown name: KeyError (sim.edits.UnknownObjectError) naming the objects there are."""
        self.world = edits.without(self.world, name)

    def object_names(self) -> tuple[str, ...]:
        """Names of the walls, boxes, cylinders and actors now in the world."""
        return edits.object_names(self.world)

    def _measure_wheels(self) -> tuple[float, float]:
        """(speed_mps, yaw_rate_rps) the motor board measures now: the wheels, not the ground.

        After a blocked step the wheel speed is zero (Sk8oDynamics.block), so a robot pushing against
        an obstacle measures no motion however hard it is commanded.
        """
        s = self.dynamics.state
        noise = self._odometry_rng.standard_normal(2) * ODOMETRY_NOISE_FRACTION
        return s.speed_mps * (1.0 + float(noise[0])), s.yaw_rate_rps * (1.0 + float(noise[1]))

    def measured_motion(self) -> tuple[float, float]:
        """(speed_mps, yaw_rate_rps) the wheels measured in the last step."""
        return self._measured

    def render(self) -> RgbdFrame:
        """The camera frame of the current world at the current pose and time (blurred by the body's
        rotation)."""
        t_s = self.time_s
        if self.renderer.world is not self.world or (self.world.actors and self.renderer.t_s != t_s):
            self.renderer.set_world(self.world, t_s)
        omega = self.dynamics.angular_velocity_camera_rps()
        frame = self.renderer.render(self.dynamics.T_world_camera(),
                                     angular_rate_rps=float(np.linalg.norm(omega)),
                                     stamp_ns=self.stamp_ns, angular_velocity_camera_rps=omega)
        frame.frame_index = self.steps
        return frame

    def truth(self) -> Truth:
        state = self.dynamics.state
        T_world_camera = self.dynamics.T_world_camera()
        T_map_camera = self.T_map_world @ T_world_camera
        T_map_body = self.T_map_world @ self.dynamics.T_world_body()
        yaw_map = float(np.arctan2(T_map_body[1, 0], T_map_body[0, 0]))
        return Truth(
            stamp_ns=self.stamp_ns, step=self.steps, world=self.world.name, state=state,
            T_world_camera=T_world_camera, T_map_camera=T_map_camera,
            robot_world=(state.x, state.y, state.yaw),
            robot_map=(float(T_map_body[0, 3]), float(T_map_body[1, 3]), yaw_map),
            in_collision=self.in_collision, contacts=self.contacts,
            min_clearance_m=nearest_obstacle(self.world, state.x, state.y, self.params.body_height_m,
                                             self.time_s).clearance_m - self.params.radius_m,
            contact_obstacle=self.contact_obstacle if self.in_collision else "",
            measured_speed_mps=self._measured[0], measured_yaw_rate_rps=self._measured[1],
            objects=self.dynamic_objects())

    def dynamic_objects(self) -> tuple[TruthObject, ...]:
        """Every actor where it is now, then the boxes and cylinders the run's starting world does not
        have as they are (added, or moved since), all in the map frame."""
        t_s = self.time_s
        people = tuple(TruthObject(a.name, "person", self._to_map(a.position(t_s), None), a.height_m,
                                   radius_m=a.radius_m) for a in self.world.actors)
        return people + self._placed_objects()

    def _placed_objects(self) -> tuple[TruthObject, ...]:
        """The boxes and cylinders not in the starting world as they were there, once per world value
        (a World changes only by being replaced, sim.edits)."""
        if self._placed[0] is not self.world:
            start = self.initial_world
            boxes = tuple(TruthObject(b.name, "box", self._to_map(b.centre_xy, b.yaw_rad), b.height_m, b.z_min_m,
                                      size_xy_m=b.size_xy) for b in self.world.boxes if b not in start.boxes)
            cylinders = tuple(TruthObject(c.name, "cylinder", self._to_map(c.centre_xy, None), c.height_m, c.z_min_m,
                                          radius_m=c.radius_m)
                              for c in self.world.cylinders if c not in start.cylinders)
            self._placed = (self.world, boxes + cylinders)
        return self._placed[1]

    def _to_map(self, xy_world: tuple[float, float], yaw_world: float | None) -> tuple[float, float, float]:
        """A world-frame centre and yaw as (x_m, y_m, yaw_rad) in the map frame; no yaw (a round object
        has none to turn) is 0."""
        T = self.T_map_world
        x = float(T[0, 0] * xy_world[0] + T[0, 1] * xy_world[1] + T[0, 3])
        y = float(T[1, 0] * xy_world[0] + T[1, 1] * xy_world[1] + T[1, 3])
        if yaw_world is None:
            return x, y, 0.0
        yaw = yaw_world + math.atan2(T[1, 0], T[0, 0])
        return x, y, math.atan2(math.sin(yaw), math.cos(yaw))


# --- bus messages -----------------------------------------------------------------------------


def truth_to_msg(truth: Truth):
    """sk8o.SimTruth of one step."""
    from bus_schemas import sk8o_msgs_pb2 as m

    msg = m.SimTruth()
    msg.timestamp.FromNanoseconds(int(truth.stamp_ns))
    msg.world = truth.world
    msg.step = truth.step
    msg.robot_world.x_m, msg.robot_world.y_m, msg.robot_world.yaw_rad = truth.robot_world
    msg.robot_map.x_m, msg.robot_map.y_m, msg.robot_map.yaw_rad = truth.robot_map
    fill_transform(msg.t_world_camera, truth.T_world_camera)
    fill_transform(msg.t_map_camera, truth.T_map_camera)
    s = truth.state
    msg.speed_mps, msg.yaw_rate_rps = s.speed_mps, s.yaw_rate_rps
    msg.pitch_rad, msg.pitch_rate_rps, msg.roll_rad = s.pitch_rad, s.pitch_rate_rps, s.roll_rad
    msg.in_collision = truth.in_collision
    msg.collisions = truth.contacts
    msg.min_clearance_m = truth.min_clearance_m
    msg.contact_obstacle = truth.contact_obstacle
    for o in truth.objects:
        msg.objects.add(name=o.name, kind=o.kind, pose_map=m.Pose2D(x_m=o.pose_map[0], y_m=o.pose_map[1],
                                                                    yaw_rad=o.pose_map[2]),
                        radius_m=o.radius_m, size_x_m=o.size_xy_m[0], size_y_m=o.size_xy_m[1],
                        height_m=o.height_m, z_min_m=o.z_min_m)
    return msg


def clock_tick(now_ns: int, rate: float):
    """The `clock` message: simulated time, and 1.0 when it runs at the wall clock's pace (0: as
    fast as the consumers answer)."""
    from bus_schemas import sk8o_msgs_pb2 as m

    tick = m.ClockTick(rate=rate)
    tick.now.FromNanoseconds(int(now_ns))
    return tick


def robot_state_msg(truth: Truth):
    """sk8o.RobotState as the motor board would report it after this step (odometry always valid)."""
    from bus_schemas import sk8o_msgs_pb2 as m

    msg = m.RobotState(battery_v=SIM_BATTERY_V, balance_mode="balancing", balancing=True,
                       measured_speed_mps=truth.measured_speed_mps,
                       measured_yaw_rate_rps=truth.measured_yaw_rate_rps, odometry_valid=True)
    msg.timestamp.FromNanoseconds(int(truth.stamp_ns))
    return msg


# --- the node ---------------------------------------------------------------------------------


class SimNode(Node):
    """``cmd/motors`` -> :class:`SimCore` -> ``camera/rgbd`` + ``sim/truth`` + ``robot/state`` (+ ``clock``)."""

    def __init__(self, world: World, bus: Bus | None = None, clock: Clock | None = None,
                 mode: str = "realtime", params: RobotParams | None = None,
                 intrinsics: Intrinsics = D455_640x480, seed: int = 0, rate_hz: float = 15.0,
                 command_timeout_s: float = 0.3, lockstep_timeout_s: float = 2.0,
                 name: str = "sim", motor_board: LcmMotorBoard | None = None) -> None:
        """``motor_board``: take the references from SK8O's LCM link instead of `cmd/motors`, and
        report the controller state there (the bridge carries it onto the bus as `robot/state`)."""
        if mode not in MODES:
            raise ValueError(f"sim mode '{mode}' is not one of {', '.join(MODES)}")
        if clock is None:
            clock = SimClock() if mode == "lockstep" else WallClock()
        if mode == "lockstep" and not isinstance(clock, SimClock):
            raise ValueError("lockstep mode needs a SimClock it can advance")
        super().__init__(name, bus, clock)
        self.mode = mode
        self.period_s = 1.0 / rate_hz
        self.command_timeout_ns = nanoseconds(command_timeout_s)
        self.lockstep_timeout_s = lockstep_timeout_s
        self.core = SimCore(world, params, intrinsics, seed, start_ns=clock.now_ns())
        self.stale_commands = 0
        self.lockstep_timeouts = 0
        self._cmd: tuple[float, float, int] | None = None  # speed, yaw rate, stamp
        self._cmd_cond = threading.Condition()
        self.motor_board = motor_board
        if motor_board is None:
            self.subscribe("cmd/motors", self._on_motors)
            self.publisher("robot/state")
        else:
            self._closables.append(motor_board)
        for topic in ("camera/rgbd", "sim/truth", "clock"):
            self.publisher(topic)

    def _on_motors(self, received: Received) -> None:
        with self._cmd_cond:
            self._cmd = (received.msg.speed_mps, received.msg.yaw_rate_rps, received.stamp_ns)
            self._cmd_cond.notify_all()

    def current_command(self) -> tuple[float, float]:
        """The newest motor references, or zero when none came within the command timeout."""
        if self.motor_board is not None:
            return self.motor_board.command()
        with self._cmd_cond:
            cmd = self._cmd
        if cmd is None:
            return 0.0, 0.0
        if self.clock.now_ns() - cmd[2] > self.command_timeout_ns:
            self.stale_commands += 1
            return 0.0, 0.0
        return cmd[0], cmd[1]

    def step_once(self) -> Truth:
        """One period: step the core with the current command and publish what it produced.

        In real time the step covers the clock time since the last one (a late timer must not
        make frames look older than they are); in lockstep it is exactly one period.
        """
        if self.mode == "realtime":
            now = self.clock.now_ns()
            dt_s = min(max((now - self.core.stamp_ns) * 1e-9, 1e-3), MAX_REALTIME_STEP_S)
            frame, truth = self.core.step(self.current_command(), dt_s, stamp_ns=max(now, self.core.stamp_ns + 1))
        else:
            frame, truth = self.core.step(self.current_command(), self.period_s)
        self.publish("camera/rgbd", frame_to_msg(frame, source="sim"), stamp_ns=frame.stamp_ns)
        self.publish("sim/truth", truth_to_msg(truth), stamp_ns=truth.stamp_ns)
        if self.motor_board is not None:
            self.motor_board.send_state(truth.stamp_ns, truth.measured_speed_mps, truth.measured_yaw_rate_rps)
        else:
            self.publish("robot/state", robot_state_msg(truth), stamp_ns=truth.stamp_ns)
        return truth

    def _publish_clock(self) -> None:
        self.publish("clock", clock_tick(self.clock.now_ns(), 0.0 if self.mode == "lockstep" else 1.0))

    def start(self) -> None:
        """Real time: step every period on the node's clock, on a timer thread."""
        if self.mode != "realtime":
            raise RuntimeError("start() runs the real-time mode; use run_lockstep() in lockstep")
        self.every(self.period_s, self.step_once, name="step")

    def run_lockstep(self, steps: int, wait_for_command: bool = True) -> Truth | None:
        """Advance ``steps`` periods as fast as the consumers answer; returns the last truth.

        After each frame it waits (up to ``lockstep_timeout_s`` of wall time) for a ``cmd/motors``
        stamped at or after the frame, then moves the sim clock to the next period.
        """
        if self.mode != "lockstep":
            raise RuntimeError("run_lockstep() needs mode='lockstep'")
        clock: SimClock = self.clock  # type: ignore[assignment]
        truth = None
        for _ in range(int(steps)):
            if self.stop_event.is_set():
                break
            clock.set_ns(self.core.stamp_ns + nanoseconds(self.period_s))
            self._publish_clock()
            truth = self.step_once()
            if wait_for_command and not self.wait_for_command(truth.stamp_ns, self.lockstep_timeout_s):
                self.lockstep_timeouts += 1
        return truth

    def wait_for_command(self, after_stamp_ns: int, timeout_s: float) -> bool:
        """Block until a ``cmd/motors`` stamped at or after ``after_stamp_ns`` has arrived."""
        with self._cmd_cond:
            return self._cmd_cond.wait_for(
                lambda: self._cmd is not None and self._cmd[2] >= after_stamp_ns or self.stop_event.is_set(),
                timeout=timeout_s)

    def stats(self) -> dict:
        out = super().stats()
        out["sim"] = {"steps": self.core.steps, "contacts": self.core.contacts,
                      "stale_commands": self.stale_commands,
                      "lockstep_timeouts": self.lockstep_timeouts}
        return out


def serve(world: str | World, bus: Bus | None = None, mode: str = "realtime", seed: int = 0,
          width: int = 640, height: int = 480, steps: int | None = None, clock: Clock | None = None,
          motor_board: LcmMotorBoard | None = None) -> int:
    """Run the sim node until SIGINT/SIGTERM (or ``steps`` lockstep periods); exit status.

    The body of ``sk8o node sim --world W``: ``world`` is a world name or YAML path;
    ``motor_board``: the LCM link instead of `cmd/motors` (the robot's own topology).
    """
    from bus.node import install_signal_handlers
    from sim.world import load_world

    if isinstance(world, str):
        world = load_world(world)
    intrinsics = D455_640x480 if (width, height) == (640, 480) else D455_640x480.scaled(width, height)
    node = SimNode(world, bus, clock, mode=mode, intrinsics=intrinsics, seed=seed, motor_board=motor_board)
    if mode == "realtime":
        node.start()
        node.spin()
        return 0
    install_signal_handlers(node.stop_event)
    try:
        while not node.stop_event.is_set():
            node.run_lockstep(steps if steps is not None else 1_000_000)
            if steps is not None:
                break
    finally:
        node.close()
    return 0
