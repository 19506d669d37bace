"""The arbiter: the last word between any command and the motors.

Order of precedence, highest first:
1. a latched e-stop: zero until a release arrives on `cmd/estop/clear` (a topic only authorised
   identities may publish, docs/security.md; a release sent on `cmd/estop` is refused and counted);
2. the joystick, while it is active and for ``manual_hold_s`` after its last active message;
3. the latest autonomy command, if it is younger than ``watchdog_s`` and the pose source (SLAM) is
   alive: a `slam/pose` or `slam/tracking` message within ``pose_timeout_s``. While SLAM reports
   tracking lost, autonomy is held to the blind-retrace limits of the safety rules;
4. otherwise zero (WATCHDOG once an auto command has been seen and gone stale, or SLAM went silent).
Every output is clipped to the limits; a NaN or infinite input becomes zero. The pose gate makes the
arbiter stop a robot whose SLAM died independently of the executive (which might be fooled, or hung).

``Arbiter`` is the pure decision (times passed in, no bus); ``ArbiterNode`` subscribes to
`cmd/auto`, `cmd/manual`, `cmd/estop`, `cmd/estop/clear`, `slam/pose` and `slam/tracking` and
publishes `cmd/motors` at 15 Hz on the node clock, and at once when the mode changes, so a watchdog
or e-stop zero is never a whole period late.
"""

from __future__ import annotations

import enum
import math
import threading
from dataclasses import dataclass
from typing import NamedTuple, Protocol, cast

from bus.node import Bus, Node, Received
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import Clock, SimClock, nanoseconds
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_RPS
from robot.publish_schedule import PublishSchedule
from skills.safety_rules import GOOD_TRACKING, RETRACE_MAX_SPEED_MPS, RETRACE_MAX_YAW_RATE_RPS, STALE_POSE_S


class ArbiterError(ValueError):
    """Arbiter settings that cannot keep the robot safe (negative limits, zero rate)."""


class Mode(enum.IntEnum):
    """Same values as ``MotorCommand.Mode`` on the bus."""

    ZERO = m.MotorCommand.ZERO
    AUTO = m.MotorCommand.AUTO
    MANUAL = m.MotorCommand.MANUAL
    ESTOP = m.MotorCommand.ESTOP
    WATCHDOG = m.MotorCommand.WATCHDOG


class VelocityLike(Protocol):
    speed_mps: float
    yaw_rate_rps: float


@dataclass(frozen=True)
class VelocityRef:
    """A velocity command without the bus message around it."""

    speed_mps: float
    yaw_rate_rps: float
    active: bool = True


@dataclass(frozen=True)
class ArbiterLimits:
    """Hard limits enforced on every output (thesis: 0.25 m/s, 30 deg/s)."""

    max_speed_mps: float = MAX_SPEED_MPS
    max_yaw_rate_rps: float = MAX_YAW_RATE_RPS

    def __post_init__(self) -> None:
        for name in ("max_speed_mps", "max_yaw_rate_rps"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ArbiterError(f"{name} must be finite and >= 0, got {value}")


class MotorOutput(NamedTuple):
    speed_mps: float
    yaw_rate_rps: float
    mode: Mode
    reason: str = ""
    limited: bool = False
    frame_stamp_ns: int = 0  # the camera frame behind the autonomy command passed on (0: none)


def _finite(cmd: VelocityLike) -> bool:
    return math.isfinite(cmd.speed_mps) and math.isfinite(cmd.yaw_rate_rps)


class Arbiter:
    """Pure arbitration state; callers pass the time of each event on their clock."""

    def __init__(self, limits: ArbiterLimits | None = None, watchdog_s: float = 0.3,
                 manual_hold_s: float = 0.5, pose_timeout_s: float | None = STALE_POSE_S) -> None:
        """``pose_timeout_s``: autonomy needs a SLAM message at least this often (None: no pose gate,
        for a robot driven by something other than SLAM)."""
        if not (watchdog_s > 0 and manual_hold_s >= 0):
            raise ArbiterError(f"watchdog_s must be > 0 and manual_hold_s >= 0, got "
                               f"{watchdog_s}, {manual_hold_s}")
        if pose_timeout_s is not None and not (math.isfinite(pose_timeout_s) and 0 < pose_timeout_s <= 5.0):
            raise ArbiterError(f"pose_timeout_s must be in (0, 5] s, got {pose_timeout_s}")
        self.limits = limits or ArbiterLimits()
        self.watchdog_ns = nanoseconds(watchdog_s)
        self.manual_hold_ns = nanoseconds(manual_hold_s)
        self.pose_timeout_ns = None if pose_timeout_s is None else nanoseconds(pose_timeout_s)
        self._slam_ns: int | None = None  # last slam/pose or slam/tracking received: SLAM is alive
        self._pose_ns: int | None = None  # the newest pose's age reference: min(receipt, data stamp)
        self._tracking_good = False
        self._auto: tuple[float, float] | None = None
        self._auto_ns: int | None = None
        self._auto_bad = False
        self._auto_frame_ns = 0
        self._manual: tuple[float, float] = (0.0, 0.0)
        self._manual_ns: int | None = None
        self._manual_bad = False
        self._estop = False
        self._estop_reason = ""
        self.rejected = 0  # non-finite commands replaced by zero

    def on_auto(self, cmd: VelocityLike, now_ns: int, frame_stamp_ns: int = 0) -> None:
        """A fresh autonomy command, received at ``now_ns``; ``frame_stamp_ns``: the camera frame it
        was computed from (carried to `cmd/motors` for latency measurement)."""
        self._auto_frame_ns = int(frame_stamp_ns)
        self._auto_bad = not _finite(cmd)
        self.rejected += self._auto_bad
        self._auto = (0.0, 0.0) if self._auto_bad else (float(cmd.speed_mps), float(cmd.yaw_rate_rps))
        self._auto_ns = int(now_ns)

    def on_manual(self, cmd: VelocityLike, now_ns: int) -> None:
        """A joystick message; an active one starts or extends manual control."""
        self._manual_bad = not _finite(cmd)
        self.rejected += self._manual_bad
        active = bool(getattr(cmd, "active", True))
        if self._manual_bad or not active:
            self._manual = (0.0, 0.0)  # released stick: hold still, then hand back
        else:
            self._manual = (float(cmd.speed_mps), float(cmd.yaw_rate_rps))
        if active:
            self._manual_ns = int(now_ns)

    def on_pose(self, now_ns: int, stamp_ns: int) -> None:
        """A `slam/pose` received at ``now_ns`` with data stamp ``stamp_ns``.

        Its age counts from the older of the two (SLAM's latency counts, a stamp from the future
        does not make it younger), the same rule as the executive's (skills.inputs.pose_age_s).
        """
        self._slam_ns = int(now_ns)
        self._pose_ns = min(int(now_ns), int(stamp_ns)) if stamp_ns > 0 else int(now_ns)
        self._tracking_good = True

    def on_tracking(self, now_ns: int, good: bool) -> None:
        """A `slam/tracking` received at ``now_ns``: SLAM is alive, and tracking or not."""
        self._slam_ns = int(now_ns)
        self._tracking_good = bool(good)

    def on_estop(self, latched: bool, reason: str = "") -> None:
        """Engage (latch) or clear the e-stop. Only an explicit clear releases it."""
        self._estop = bool(latched)
        self._estop_reason = reason

    @property
    def estop_engaged(self) -> bool:
        return self._estop

    def output(self, now_ns: int) -> MotorOutput:
        """What the motors get at ``now_ns``."""
        if self._estop:
            return MotorOutput(0.0, 0.0, Mode.ESTOP, self._estop_reason or "e-stop engaged")
        if self._manual_ns is not None and now_ns - self._manual_ns <= self.manual_hold_ns:
            if self._manual_bad:
                return MotorOutput(0.0, 0.0, Mode.MANUAL, "non-finite joystick command replaced by zero")
            return self._clipped(*self._manual, Mode.MANUAL, "joystick active")
        if self._auto_ns is None:
            return MotorOutput(0.0, 0.0, Mode.ZERO, "no command yet")
        age_ns = now_ns - self._auto_ns
        if age_ns > self.watchdog_ns:
            return MotorOutput(0.0, 0.0, Mode.WATCHDOG,
                               f"no auto command for {age_ns / 1e9:.2f} s (limit {self.watchdog_ns / 1e9:.2f} s)")
        if self._auto_bad:
            return MotorOutput(0.0, 0.0, Mode.ZERO, "non-finite auto command replaced by zero")
        assert self._auto is not None
        if self.pose_timeout_ns is not None:
            if self._slam_ns is None:
                return MotorOutput(0.0, 0.0, Mode.ZERO, "no pose from SLAM yet")
            silent_ns = now_ns - self._slam_ns
            if silent_ns > self.pose_timeout_ns:
                return MotorOutput(0.0, 0.0, Mode.WATCHDOG,
                                   f"no pose from SLAM for {silent_ns / 1e9:.2f} s "
                                   f"(limit {self.pose_timeout_ns / 1e9:.2f} s)")
            # SLAM alive but lost, or tracking "ok" without a fresh pose (a restarted SLAM that is
            # not aligned yet): the robot is blind, whatever the executive thinks.
            pose_fresh = self._pose_ns is not None and now_ns - self._pose_ns <= self.pose_timeout_ns
            if not (self._tracking_good and pose_fresh):
                return self._blind(*self._auto)._replace(frame_stamp_ns=self._auto_frame_ns)
        return self._clipped(*self._auto, Mode.AUTO, "")._replace(frame_stamp_ns=self._auto_frame_ns)

    def _blind(self, speed: float, yaw_rate: float) -> MotorOutput:
        """Blind: at most a retrace (skills.safety_rules), whatever autonomy asks: reversing, at most
        0.10 m/s and 15 deg/s, never forward and never a turn on the spot."""
        s = min(max(speed, -RETRACE_MAX_SPEED_MPS), 0.0)
        w = 0.0 if s == 0.0 else min(max(yaw_rate, -RETRACE_MAX_YAW_RATE_RPS), RETRACE_MAX_YAW_RATE_RPS)
        out = self._clipped(s, w, Mode.AUTO, "no fresh tracked pose: blind-retrace limits")
        return out._replace(limited=out.limited or (s, w) != (speed, yaw_rate))

    def _clipped(self, speed: float, yaw_rate: float, mode: Mode, reason: str) -> MotorOutput:
        lim = self.limits
        s = min(max(speed, -lim.max_speed_mps), lim.max_speed_mps)
        w = min(max(yaw_rate, -lim.max_yaw_rate_rps), lim.max_yaw_rate_rps)
        limited = (s != speed) or (w != yaw_rate)
        if limited:
            reason = (reason + "; " if reason else "") + "clipped to limits"
        return MotorOutput(s, w, mode, reason, limited)


INPUTS = ("cmd/auto", "cmd/manual", "cmd/estop", "cmd/estop/clear", "slam/pose", "slam/tracking")


def _received_ns(r: Received) -> int:
    """When ``r`` arrived (``Received`` fills it in from the stamp when it is not given)."""
    if r.received_ns is None:
        raise ValueError(f"{r.topic}: message without a receipt time")
    return r.received_ns


class ArbiterNode(Node):
    """Bus adapter around :class:`Arbiter`.

    Checks at ``check_hz`` on the node clock and publishes `cmd/motors` every 1/``rate_hz`` s,
    and at once on a mode change or an e-stop. ``run_timer=False`` leaves the stepping to the
    caller (lockstep simulation and tests call :meth:`step`).
    """

    def __init__(self, bus: Bus | None = None, clock: Clock | None = None, *,
                 limits: ArbiterLimits | None = None, watchdog_s: float = 0.3,
                 manual_hold_s: float = 0.5, pose_timeout_s: float | None = STALE_POSE_S,
                 rate_hz: float = 15.0, check_hz: float = 60.0,
                 run_timer: bool = True, name: str = "arbiter") -> None:
        if not (rate_hz > 0 and check_hz >= rate_hz):
            raise ArbiterError(f"need rate_hz > 0 and check_hz >= rate_hz, got {rate_hz}, {check_hz}")
        super().__init__(name, bus, clock)
        self.core = Arbiter(limits, watchdog_s, manual_hold_s, pose_timeout_s)
        self.schedule = PublishSchedule(rate_hz, check_hz)
        self.period_ns = self.schedule.period_ns
        self._lock = threading.Condition()
        self._last_mode: Mode | None = None
        self._received: dict[str, int] = {name: 0 for name in INPUTS}
        self.steps = 0
        self._publish_on_auto = run_timer  # stepped by a caller (lockstep, tests): the caller decides
        self.publisher("cmd/motors")
        self.subscribe("cmd/auto", self._on_auto)
        self.subscribe("cmd/manual", self._on_manual)
        self.subscribe("cmd/estop", self._on_estop)
        self.subscribe("cmd/estop/clear", self._on_estop_clear)
        self.subscribe("slam/pose", self._on_pose)
        self.subscribe("slam/tracking", self._on_tracking)
        if run_timer:
            self.every(1.0 / check_hz, self.step, name="arbiter")

    # --- inputs (Zenoh threads) ----------------------------------------------------------
    def _on_auto(self, r: Received) -> None:
        with self._lock:
            frame_ns = r.msg.frame_stamp.ToNanoseconds() if r.msg.HasField("frame_stamp") else 0
            self.core.on_auto(r.msg, self.clock.now_ns(), frame_ns)
            self._count("cmd/auto")
        if self._publish_on_auto:
            self.step(fresh=True)  # pass a new decision on at once, not at the next timer period

    def _on_manual(self, r: Received) -> None:
        with self._lock:
            self.core.on_manual(r.msg, self.clock.now_ns())
            self._count("cmd/manual")

    def _on_estop(self, r: Received) -> None:
        """Anyone may stop the robot; a release here is refused (it must come on cmd/estop/clear)."""
        with self._lock:
            if r.msg.engaged:
                self.core.on_estop(True, r.msg.reason)
            else:
                self.refuse("cmd/estop", f"release from '{r.sender}' ignored: releases come on cmd/estop/clear")
            self._count("cmd/estop")
        self.step()  # an e-stop goes out now, not at the next period

    def _on_estop_clear(self, r: Received) -> None:
        """The authorised release (access control decides who may publish here)."""
        with self._lock:
            if not r.msg.engaged:
                self.core.on_estop(False, "")
            else:  # an engage sent to the release topic still stops: stopping is never refused
                self.core.on_estop(True, r.msg.reason)
            self._count("cmd/estop/clear")
        self.step()

    def _on_pose(self, r: Received) -> None:
        with self._lock:
            self.core.on_pose(_received_ns(r), r.msg.timestamp.ToNanoseconds() or r.stamp_ns)
            self._count("slam/pose")

    def _on_tracking(self, r: Received) -> None:
        with self._lock:
            self.core.on_tracking(_received_ns(r), r.msg.state in GOOD_TRACKING)
            self._count("slam/tracking")

    def _count(self, name: str) -> None:
        self._received[name] += 1
        self._lock.notify_all()

    def wait_received(self, name: str, count: int, timeout_s: float = 5.0) -> bool:
        """Block until ``count`` messages of input ``name`` have been applied (lockstep, tests)."""
        with self._lock:
            return self._lock.wait_for(lambda: self._received[name] >= count, timeout_s)

    def wait_steps(self, count: int, timeout_s: float = 5.0) -> bool:
        """Block until :meth:`step` has run ``count`` times in total."""
        with self._lock:
            return self._lock.wait_for(lambda: self.steps >= count, timeout_s)

    # --- output --------------------------------------------------------------------------
    def step(self, fresh: bool = False) -> MotorOutput:
        """Evaluate now; publish when a period has passed, the mode changed or (``fresh``) a new
        autonomy command arrived. A fresh command restarts the period, so a 15 Hz executive gives
        15 Hz on the motors, each command sent as soon as it is decided."""
        with self._lock:
            now_ns = self.clock.now_ns()
            out = self.core.output(now_ns)
            on_time = self.schedule.due(now_ns, fresh)
            if on_time or out.mode != self._last_mode:
                msg = m.MotorCommand(speed_mps=out.speed_mps, yaw_rate_rps=out.yaw_rate_rps,
                                     # Mode's values are MotorCommand.Mode's (see Mode)
                                     mode=cast("m.MotorCommand.Mode", int(out.mode)),
                                     reason=out.reason, limited=out.limited)
                msg.timestamp.FromNanoseconds(now_ns)
                if out.frame_stamp_ns:
                    msg.frame_stamp.FromNanoseconds(out.frame_stamp_ns)
                self.publish("cmd/motors", msg, stamp_ns=now_ns)
                self._last_mode = out.mode
                self.schedule.sent(now_ns, fresh, on_time)
            self.steps += 1
            self._lock.notify_all()
            return out

    def close(self) -> None:
        """Stop the timer at once; a simulated clock's waiters are woken so close never lags."""
        self.stop_event.set()
        if isinstance(self.clock, SimClock):
            self.clock.advance_s(0.0)
        super().close()


def run(bus: Bus | None = None, clock: Clock | None = None, **settings) -> None:
    """`sk8o node arbiter`: run the arbiter until SIGINT/SIGTERM."""
    ArbiterNode(bus, clock, **settings).spin()
