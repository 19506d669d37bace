"""The LCM bridge: bus `cmd/motors` (SI) -> the motor controller's motion reference (robot units).

The bridge is the last line of defence before the wheels. It sends zero references on its own when
the bus goes silent (no `cmd/motors` for ``silence_s``), when a watched node (the arbiter, the
executive, SLAM) loses its liveliness token, or when the pose source goes silent (no `slam/pose` or
`slam/tracking` for ``pose_timeout_s``) in any mode but MANUAL, and only resumes once all are healthy
again. It needs no executive and no arbiter to decide that. It also
carries the robot's other LCM traffic onto the bus: joystick -> `cmd/manual` (the arbiter lets it
override autonomy), the pad's e-stop and release buttons -> `cmd/estop` / `cmd/estop/clear`, and controller
state -> `robot/state` (with the wheels' measured speed and yaw rate converted to SI by the same factors as
the motion reference).

``BridgeCore`` is the pure decision (times passed in, no bus, no LCM); ``LcmBridge`` is the adapter.
"""

from __future__ import annotations

import logging
import math
import threading
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, NamedTuple

import zenoh

from bus.node import LIVELINESS_PREFIX, Bus, Node, Received
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.lcm_gen.sk8o_lcm import joystick_t, motion_ref_t, robot_state_t
from bus_schemas.lcm_link import DEFAULT_LCM_URL, JOYSTICK_CHANNEL, MOTION_REF_CHANNEL, ROBOT_STATE_CHANNEL
from common.clock import Clock, nanoseconds
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_RPS
from common.recording import McapRecordingWriter
from robot.publish_schedule import PublishSchedule

log = logging.getLogger("sk8o.robot.bridge")

LCM_SCHEMA_DIR = Path(__file__).resolve().parents[1] / "bus_schemas" / "lcm"


class ScaleConfigError(ValueError):
    """A reference scale that would send the robot somewhere other than the bus asked."""


@dataclass(frozen=True)
class ReferenceScale:
    """SI <-> robot reference units, as pairs the way the thesis states them (8 = 0.25 m/s, 1.0 = 30 deg/s).

    ``max_*_ref`` clip what is sent, whatever the bus asks (the arbiter clips first; this is a second fence).
    """

    velocity_ref: float = 8.0
    velocity_mps: float = 0.25
    yaw_rate_ref: float = 1.0
    yaw_rate_dps: float = 30.0
    max_velocity_ref: float = 8.0
    max_yaw_rate_ref: float = 1.0

    # Plausible ranges: a factor outside them is a typo (cm/s for m/s, rad for deg), not a robot.
    RANGES = {
        "velocity_ref": (1e-3, 1000.0),
        "velocity_mps": (1e-3, 3.0),
        "yaw_rate_ref": (1e-3, 100.0),
        "yaw_rate_dps": (1.0, 360.0),
        "max_velocity_ref": (0.0, 1000.0),
        "max_yaw_rate_ref": (0.0, 100.0),
    }

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ScaleConfigError(f"scale.{f.name} must be a number, got {value!r}")
            lo, hi = self.RANGES[f.name]
            if not (math.isfinite(value) and lo <= value <= hi):
                raise ScaleConfigError(f"scale.{f.name} = {value} is outside [{lo:g}, {hi:g}]")

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> "ReferenceScale":
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise ScaleConfigError(f"scale must be a mapping of {sorted(cls.RANGES)}, got {data!r}")
        unknown = set(data) - set(cls.RANGES)
        if unknown:
            raise ScaleConfigError(f"unknown scale setting(s) {sorted(unknown)}; known: {sorted(cls.RANGES)}")
        return cls(**data)

    @property
    def ref_per_mps(self) -> float:
        return self.velocity_ref / self.velocity_mps

    @property
    def ref_per_rps(self) -> float:
        return self.yaw_rate_ref / math.radians(self.yaw_rate_dps)

    def to_robot(self, speed_mps: float, yaw_rate_rps: float) -> tuple[float, float, bool]:
        """(velocity_ref, yaw_rate_ref, clipped); non-finite input becomes zero."""
        if not (math.isfinite(speed_mps) and math.isfinite(yaw_rate_rps)):
            return 0.0, 0.0, True
        v = speed_mps * self.ref_per_mps
        w = yaw_rate_rps * self.ref_per_rps
        vc = min(max(v, -self.max_velocity_ref), self.max_velocity_ref)
        wc = min(max(w, -self.max_yaw_rate_ref), self.max_yaw_rate_ref)
        return vc, wc, (vc != v or wc != w)

    def to_si(self, velocity_ref: float, yaw_rate_ref: float) -> tuple[float, float]:
        return velocity_ref / self.ref_per_mps, yaw_rate_ref / self.ref_per_rps


class Reference(NamedTuple):
    velocity_ref: float
    yaw_rate_ref: float
    mode: int
    bridge_zero: bool
    reason: str = ""


@dataclass
class BridgeCore:
    """Which reference goes to the motors at a given time (pure: times passed in)."""

    scale: ReferenceScale = field(default_factory=ReferenceScale)
    silence_s: float = 0.3
    pose_timeout_s: float | None = 0.3  # None: no pose gate (a robot without SLAM)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.silence_s) and 0 < self.silence_s <= 5.0):
            raise ScaleConfigError(f"silence_s must be in (0, 5] s, got {self.silence_s}")
        if self.pose_timeout_s is not None and not (
                math.isfinite(self.pose_timeout_s) and 0 < self.pose_timeout_s <= 5.0):
            raise ScaleConfigError(f"pose_timeout_s must be in (0, 5] s, got {self.pose_timeout_s}")
        self._silence_ns = nanoseconds(self.silence_s)
        self._pose_timeout_ns = None if self.pose_timeout_s is None else nanoseconds(self.pose_timeout_s)
        self._pose_ns: int | None = None
        self._cmd: tuple[float, float, int] | None = None
        self._cmd_ns: int | None = None
        self._gone: set[str] = set()

    def on_motors(self, speed_mps: float, yaw_rate_rps: float, mode: int, now_ns: int) -> None:
        self._cmd = (float(speed_mps), float(yaw_rate_rps), int(mode))
        self._cmd_ns = int(now_ns)

    def on_pose_source(self, now_ns: int) -> None:
        """A `slam/pose` or `slam/tracking` message received at ``now_ns``."""
        self._pose_ns = int(now_ns)

    def on_node_gone(self, name: str) -> None:
        self._gone.add(name)

    def on_node_back(self, name: str) -> None:
        self._gone.discard(name)

    @property
    def gone(self) -> frozenset[str]:
        return frozenset(self._gone)

    def reference(self, now_ns: int) -> Reference:
        if self._gone:
            return Reference(0.0, 0.0, m.MotorCommand.ZERO, True, f"node(s) gone: {', '.join(sorted(self._gone))}")
        if self._cmd is None or self._cmd_ns is None:
            return Reference(0.0, 0.0, m.MotorCommand.ZERO, True, "no cmd/motors yet")
        age_ns = now_ns - self._cmd_ns
        if age_ns > self._silence_ns:
            return Reference(0.0, 0.0, m.MotorCommand.ZERO, True,
                             f"no cmd/motors for {age_ns / 1e9:.2f} s (limit {self.silence_s:.2f} s)")
        speed, yaw_rate, mode = self._cmd
        moving = speed != 0.0 or yaw_rate != 0.0
        if moving and mode != m.MotorCommand.MANUAL and self._pose_timeout_ns is not None:
            if self._pose_ns is None:
                return Reference(0.0, 0.0, mode, True, "no pose from SLAM yet")
            silent_ns = now_ns - self._pose_ns
            if silent_ns > self._pose_timeout_ns:
                return Reference(0.0, 0.0, mode, True, f"no pose from SLAM for {silent_ns / 1e9:.2f} s "
                                                       f"(limit {self.pose_timeout_s:.2f} s)")
        v, w, clipped = self.scale.to_robot(speed, yaw_rate)
        return Reference(v, w, mode, False, "clipped to the robot's reference limits" if clipped else "")


@dataclass(frozen=True)
class JoystickScale:
    """Full stick deflection in SI; inside ``deadzone`` the stick reads zero.

    ``estop_button`` engages the e-stop when pressed; pressing ``clear_button`` while the dead-man is
    held releases it. The pad is local to the robot and the bridge carries the robot's identity, so
    this is the one release that needs no operator credentials (docs/security.md).
    """

    max_speed_mps: float = MAX_SPEED_MPS
    max_yaw_rate_rps: float = MAX_YAW_RATE_RPS
    deadzone: float = 0.05
    estop_button: int = 1  # B on an Xbox pad
    clear_button: int = 7  # START

    def __post_init__(self) -> None:
        if not (0 <= self.max_speed_mps <= 3.0 and 0 <= self.max_yaw_rate_rps <= 2 * math.pi
                and 0 <= self.deadzone < 1 and 0 <= self.estop_button < 128 and 0 <= self.clear_button < 128
                and self.estop_button != self.clear_button):
            raise ScaleConfigError(f"joystick scale out of range: {self}")


def pressed(js: joystick_t, button: int) -> bool:
    return 0 <= button < min(int(js.num_buttons), len(js.buttons)) and bool(js.buttons[button])


def joystick_to_manual(js: joystick_t, scale: JoystickScale) -> m.VelocityCommand:
    """The pad's axes -> `cmd/manual`; ``active`` is the dead-man button, so a release hands back."""

    def axis(value: float) -> float:
        if not math.isfinite(value) or abs(value) < scale.deadzone:
            return 0.0
        return min(max(value, -1.0), 1.0)

    return m.VelocityCommand(speed_mps=axis(js.velocity_axis) * scale.max_speed_mps,
                             yaw_rate_rps=axis(js.yaw_axis) * scale.max_yaw_rate_rps,
                             source="joystick", active=bool(js.deadman))


def state_to_msg(st: robot_state_t, scale: ReferenceScale | None = None) -> m.RobotState:
    """The motor board's state -> `robot/state`, measured motion in SI by the motion reference's factors.

    Without ``odometry_valid`` the measured fields stay zero, whatever the board put in them; a
    non-finite measurement makes the odometry invalid rather than reach the bus.
    """
    msg = m.RobotState(battery_v=st.battery_v, balance_mode=st.balance_mode, balancing=bool(st.balancing))
    msg.timestamp.FromMicroseconds(int(st.utime))
    valid = bool(st.odometry_valid) and math.isfinite(st.velocity_measured) and math.isfinite(st.yaw_rate_measured)
    if valid:
        msg.measured_speed_mps, msg.measured_yaw_rate_rps = (scale or ReferenceScale()).to_si(
            st.velocity_measured, st.yaw_rate_measured)
    msg.odometry_valid = valid
    return msg


@dataclass(frozen=True)
class LcmChannels:
    motion_ref: str = MOTION_REF_CHANNEL
    joystick: str = JOYSTICK_CHANNEL
    robot_state: str = ROBOT_STATE_CHANNEL


def open_lcm(url: str):
    """An LCM instance, or a :class:`BridgeError` saying what is wrong with the URL or network."""
    import lcm

    try:
        return lcm.LCM(url)
    except (RuntimeError, OSError) as exc:
        hint = (" (UDP multicast on loopback needs a route: ip route add 239.0.0.0/8 dev lo)"
                if url.startswith("udpm://") else "")
        raise BridgeError(f"cannot open LCM at '{url}': {exc}{hint}") from exc


class BridgeError(RuntimeError):
    """The bridge cannot reach the robot's LCM network."""


class LcmBridge(Node):
    """Bus <-> LCM adapter around :class:`BridgeCore`.

    Checks at ``check_hz`` and publishes the motion reference every 1/``rate_hz`` s, and at once when
    the bridge starts or stops forcing zero (a dead executive is never a whole period late).
    ``record`` receives every LCM message crossing the edge, bytes unchanged.
    """

    def __init__(self, bus: Bus | None = None, clock: Clock | None = None, *,
                 lcm_url: str = DEFAULT_LCM_URL, scale: ReferenceScale | None = None,
                 joystick: JoystickScale | None = None, channels: LcmChannels | None = None,
                 silence_s: float = 0.3, pose_timeout_s: float | None = 0.3,
                 rate_hz: float = 15.0, check_hz: float = 60.0,
                 watch: tuple[str, ...] = ("arbiter", "executive", "slam"),
                 record: McapRecordingWriter | None = None, name: str = "bridge") -> None:
        if not (0 < rate_hz <= check_hz):
            raise ScaleConfigError(f"need 0 < rate_hz <= check_hz, got {rate_hz}, {check_hz}")
        self.core = BridgeCore(scale or ReferenceScale(), silence_s, pose_timeout_s)
        self.joystick_scale = joystick or JoystickScale()
        self.channels = channels or LcmChannels()
        self.lc = open_lcm(lcm_url)
        super().__init__(name, bus, clock)
        self.record = record
        self.schedule = PublishSchedule(rate_hz, check_hz)
        self.period_ns = self.schedule.period_ns
        self._last_zero: bool | None = None
        self._lock = threading.Lock()
        self._seq = 0
        self._closed = False
        self.sent = 0
        self.last_sent: Reference | None = None
        self.publisher("cmd/manual")
        self.publisher("robot/state")
        self.publisher("cmd/estop")
        self.publisher("cmd/estop/clear")
        self._stop_held = self._clear_held = False
        self.subscribe("cmd/motors", self._on_motors, only_senders=True)  # the arbiter's, never a replay's
        self.subscribe("slam/pose", self._on_pose_source)
        self.subscribe("slam/tracking", self._on_pose_source)
        for node_name in watch:
            self._closables.append(self._watch(node_name))
        self.lc.subscribe(self.channels.joystick, self._on_joystick)
        self.lc.subscribe(self.channels.robot_state, self._on_state)
        self._lcm_thread = threading.Thread(target=self._lcm_loop, name=f"{name}:lcm", daemon=True)
        self._lcm_thread.start()
        self._threads.append(self._lcm_thread)
        self.step()  # zero goes out at once: the robot never waits for the first bus command
        self.every(1.0 / check_hz, self.step, name="bridge")

    # --- bus side ---------------------------------------------------------------------------
    def _on_motors(self, r: Received) -> None:
        with self._lock:
            self.core.on_motors(r.msg.speed_mps, r.msg.yaw_rate_rps, r.msg.mode, self.clock.now_ns())
        self.step(fresh=True)  # on to the wheels at once, not at the next period

    def _on_pose_source(self, r: Received) -> None:
        with self._lock:
            self.core.on_pose_source(self.clock.now_ns())

    def _watch(self, node_name: str):
        """Liveliness of one node: gone -> zero now; back -> allowed again."""
        key = self.bus.key(f"{LIVELINESS_PREFIX}/{node_name}")

        def on_sample(sample: zenoh.Sample) -> None:
            with self._lock:
                if sample.kind == zenoh.SampleKind.DELETE:
                    self.core.on_node_gone(node_name)
                    log.warning("%s: node '%s' is gone: sending zero references", self.name, node_name)
                else:
                    self.core.on_node_back(node_name)
            self.step()

        return self.bus.session.liveliness().declare_subscriber(key, on_sample, history=True)

    # --- LCM side ---------------------------------------------------------------------------
    def _lcm_loop(self) -> None:
        while not self.stop_event.is_set():
            try:
                self.lc.handle_timeout(50)
            except Exception as exc:  # noqa: BLE001 - a bad datagram must not stop the bridge
                self._stats["lcm"].callback_errors += 1
                self._report("lcm", f"{type(exc).__name__}: {exc}")

    def _record(self, channel: str, data: bytes, type_name: str) -> None:
        if self.record is None:
            return
        schema = (LCM_SCHEMA_DIR / f"{type_name}.lcm").read_bytes()
        self.record.write_raw(f"lcm/{channel}", data, self.clock.now_ns(), encoding="lcm",
                              schema_name=f"sk8o_lcm.{type_name}", schema_encoding="lcm", schema_data=schema)

    def _on_joystick(self, channel: str, data: bytes) -> None:
        self._record(channel, data, "joystick_t")
        try:
            js = joystick_t.decode(data)
        except ValueError as exc:
            self._stats["lcm:joystick"].malformed += 1
            self._report("lcm:joystick", f"malformed joystick message dropped: {exc}")
            return
        msg = joystick_to_manual(js, self.joystick_scale)
        msg.timestamp.FromNanoseconds(self.clock.now_ns())
        self.publish("cmd/manual", msg)
        self._joystick_estop(js)

    def _joystick_estop(self, js: joystick_t) -> None:
        """E-stop buttons, on the press (not while held): engage, or release with the dead-man held."""
        sc = self.joystick_scale
        stop, clear = pressed(js, sc.estop_button), pressed(js, sc.clear_button) and bool(js.deadman)
        if stop and not self._stop_held:
            e = m.EStop(engaged=True, reason="joystick e-stop button", source="joystick")
            e.timestamp.FromNanoseconds(self.clock.now_ns())
            self.publish("cmd/estop", e)
        elif clear and not self._clear_held and not stop:
            e = m.EStop(engaged=False, reason="released at the joystick", source="joystick")
            e.timestamp.FromNanoseconds(self.clock.now_ns())
            self.publish("cmd/estop/clear", e)
        self._stop_held, self._clear_held = stop, clear

    def _on_state(self, channel: str, data: bytes) -> None:
        self._record(channel, data, "robot_state_t")
        try:
            st = robot_state_t.decode(data)
        except ValueError as exc:
            self._stats["lcm:robot_state"].malformed += 1
            self._report("lcm:robot_state", f"malformed robot state dropped: {exc}")
            return
        self.publish("robot/state", state_to_msg(st, self.core.scale))

    # --- output -----------------------------------------------------------------------------
    def step(self, fresh: bool = False) -> Reference:
        """Evaluate now; send when a period has passed, the bridge's zeroing changed or (``fresh``)
        a new `cmd/motors` arrived; a fresh send restarts the period (15 Hz in, 15 Hz out)."""
        with self._lock:
            if self._closed:
                return Reference(0.0, 0.0, m.MotorCommand.ZERO, True, "bridge stopping")
            now_ns = self.clock.now_ns()
            ref = self.core.reference(now_ns)
            on_time = self.schedule.due(now_ns, fresh)
            if on_time or ref.bridge_zero != self._last_zero:
                if ref.bridge_zero != self._last_zero and ref.bridge_zero and self._last_zero is not None:
                    log.warning("%s: zero references: %s", self.name, ref.reason)
                self._send(ref, now_ns)
                self._last_zero = ref.bridge_zero
                self.schedule.sent(now_ns, fresh, on_time)
            return ref

    def _send(self, ref: Reference, now_ns: int) -> None:
        self._seq = (self._seq + 1) & 0x7FFFFFFF
        out = motion_ref_t()
        out.utime = now_ns // 1000
        out.seq = self._seq
        out.velocity_ref = ref.velocity_ref
        out.yaw_rate_ref = ref.yaw_rate_ref
        out.mode = int(ref.mode)
        out.bridge_zero = int(ref.bridge_zero)
        data = out.encode()
        self.lc.publish(self.channels.motion_ref, data)
        self._record(self.channels.motion_ref, data, "motion_ref_t")
        self.sent += 1
        self.last_sent = ref

    def close(self) -> None:
        """Stop the timer and the LCM thread, then send one last zero: the motors never keep a reference."""
        if self._closed:
            return
        self._closed = True
        super().close()  # joins the timer first, so nothing can follow the final zero
        with self._lock:
            self._send(Reference(0.0, 0.0, m.MotorCommand.ZERO, True, "bridge stopping"), self.clock.now_ns())


def run(bus: Bus | None = None, clock: Clock | None = None, **settings: Any) -> None:
    """`sk8o bridge`: run until SIGINT/SIGTERM."""
    LcmBridge(bus, clock, **settings).spin()


__all__ = ["BridgeCore", "BridgeError", "DEFAULT_LCM_URL", "JoystickScale", "LcmBridge", "LcmChannels",
           "Reference", "ReferenceScale", "ScaleConfigError", "joystick_to_manual", "open_lcm", "run",
           "state_to_msg"]
