"""The arbiter node over real Zenoh sessions, driven by a simulated clock (no sleeps)."""

import queue

import pytest

from bus import Bus, Node, SimClock
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import nanoseconds
from robot.arbiter import INPUTS, ArbiterLimits, ArbiterNode, Mode

TIMEOUT_S = 5.0


class Harness:
    """A test-side node that talks to an arbiter node and collects `cmd/motors`."""

    def __init__(self, robot_bus: Bus, test_bus: Bus, **settings) -> None:
        self.clock = SimClock(nanoseconds(100.0))
        self.arbiter = ArbiterNode(robot_bus, self.clock, **settings)
        self.node = Node("arbiter-test", test_bus, self.clock)
        self.motors: queue.Queue = queue.Queue()
        self.node.subscribe("cmd/motors", lambda r: self.motors.put(r))
        self.sent = {name: 0 for name in INPUTS}
        self.slam_alive = True  # a live SLAM: a pose before every auto command and every check
        self._wait_until_connected()

    def _wait_until_connected(self) -> None:
        for name in INPUTS:
            pub = self.node.publisher(name)
            assert _wait_for(pub.matching), f"no subscriber matched {name}"
        assert _wait_for(self.arbiter.publisher("cmd/motors").matching)

    def send(self, name: str, msg) -> None:
        self.node.publish(name, msg)
        self.sent[name] += 1
        assert self.arbiter.wait_received(name, self.sent[name], TIMEOUT_S), f"{name} not received"

    def pose(self) -> None:
        self.send("slam/pose", m.SlamPose(source="test"))

    def tracking(self, state: int) -> None:
        self.send("slam/tracking", m.TrackingStatus(state=state))

    def auto(self, speed_mps: float, yaw_rate_rps: float) -> None:
        if self.slam_alive:
            self.pose()
        self.send("cmd/auto", m.VelocityCommand(speed_mps=speed_mps, yaw_rate_rps=yaw_rate_rps,
                                                source="test"))

    def manual(self, speed_mps: float, yaw_rate_rps: float, active: bool = True) -> None:
        self.send("cmd/manual", m.VelocityCommand(speed_mps=speed_mps, yaw_rate_rps=yaw_rate_rps,
                                                  source="joystick", active=active))

    def estop(self, engaged: bool) -> None:
        """Engage on cmd/estop; release on cmd/estop/clear (the authorised topic)."""
        self.send("cmd/estop" if engaged else "cmd/estop/clear",
                  m.EStop(engaged=engaged, reason="test stop" if engaged else ""))

    def advance(self, dt_s: float) -> None:
        """Move the clock one check period and wait until the node has stepped once more."""
        if self.slam_alive:
            self.pose()
        steps = self.arbiter.steps
        self.clock.advance_s(dt_s)
        assert self.arbiter.wait_steps(steps + 1, TIMEOUT_S)

    def published(self) -> int:
        return self.arbiter.stats().get("cmd/motors", {}).get("published", 0)

    def next_motor(self):
        return self.motors.get(timeout=TIMEOUT_S)

    def latest_motor(self):
        """Newest `cmd/motors` after everything published so far has arrived."""
        expected = self.published()
        got = None
        while self.node.stats().get("cmd/motors", {}).get("received", 0) < expected or got is None:
            got = self.next_motor()
        while not self.motors.empty():
            got = self.motors.get_nowait()
        return got

    def close(self) -> None:
        self.node.close()
        self.arbiter.close()


def _wait_for(predicate, timeout_s: float = TIMEOUT_S) -> bool:
    import threading
    done = threading.Event()
    for _ in range(int(timeout_s / 0.01)):
        if predicate():
            return True
        done.wait(0.01)  # waiting for Zenoh's declaration to propagate, not for our own work
    return predicate()


CHECK_S = 1.0 / 60.0


@pytest.fixture
def harness(bus_pair):
    h = Harness(*bus_pair, check_hz=60.0, rate_hz=15.0)
    yield h
    h.close()


def test_manual_overrides_auto_over_the_bus(harness):
    harness.auto(0.2, 0.0)
    harness.manual(-0.1, 0.2)
    harness.advance(CHECK_S)
    out = harness.latest_motor().msg
    assert (out.mode, out.speed_mps, out.yaw_rate_rps) == (Mode.MANUAL, -0.1, 0.2)


def test_limits_clip_what_reaches_the_motors(harness):
    harness.auto(0.9, -2.0)
    harness.advance(CHECK_S)
    out = harness.latest_motor().msg
    limits = ArbiterLimits()
    assert out.mode == Mode.AUTO and out.limited
    assert out.speed_mps == limits.max_speed_mps
    assert out.yaw_rate_rps == pytest.approx(-limits.max_yaw_rate_rps)


def test_watchdog_zeroes_motors_within_035_s_of_last_auto(harness):
    harness.auto(0.2, 0.1)
    t_auto_ns = harness.clock.now_ns()
    for _ in range(int(0.5 / CHECK_S)):
        harness.advance(CHECK_S)
    zeroed_ns = None
    expected = harness.published()
    seen = 0
    while seen < expected:
        r = harness.next_motor()
        seen += 1
        if r.msg.mode == Mode.WATCHDOG and zeroed_ns is None:
            assert (r.msg.speed_mps, r.msg.yaw_rate_rps) == (0.0, 0.0)
            zeroed_ns = r.stamp_ns
            assert "no auto command" in r.msg.reason  # SLAM stayed alive: the auto watchdog fired
        if zeroed_ns is None:
            assert r.msg.mode == Mode.AUTO
    assert zeroed_ns is not None, "watchdog never fired"
    assert (zeroed_ns - t_auto_ns) / 1e9 <= 0.35


def test_motors_publish_at_15_hz_on_the_node_clock(harness):
    harness.auto(0.1, 0.0)
    start = harness.published()
    for _ in range(15):  # a quarter second of checks at 60 Hz, auto kept fresh
        harness.advance(CHECK_S)
    assert harness.published() - start in (3, 4)


def test_estop_latches_until_cleared_over_the_bus(harness):
    harness.auto(0.2, 0.0)
    harness.estop(True)
    out = harness.latest_motor().msg
    assert (out.mode, out.speed_mps) == (Mode.ESTOP, 0.0)
    for _ in range(3):
        harness.auto(0.2, 0.0)
        harness.manual(0.2, 0.0)
        harness.advance(CHECK_S * 4)
        assert harness.latest_motor().msg.mode == Mode.ESTOP
    harness.estop(False)
    harness.advance(1.0)  # let the manual hold lapse
    harness.auto(0.2, 0.0)
    harness.advance(CHECK_S)
    out = harness.latest_motor().msg
    assert (out.mode, out.speed_mps) == (Mode.AUTO, 0.2)


def _first_zero_after(harness, start_ns: int):
    """Stamp and message of the first zero `cmd/motors` published at or after ``start_ns``."""
    expected = harness.published()
    seen = 0
    while seen < expected:
        r = harness.next_motor()
        seen += 1
        if r.stamp_ns >= start_ns and (r.msg.speed_mps, r.msg.yaw_rate_rps) == (0.0, 0.0):
            return r
    return None


def test_a_silent_pose_source_zeroes_the_motors_within_035_s_although_autonomy_keeps_driving(harness):
    """SLAM killed (its last pose may even be stamped in the future): the arbiter stops the robot
    on its own, whatever the executive keeps sending."""
    harness.auto(0.2, 0.1)
    harness.advance(CHECK_S)
    assert harness.latest_motor().msg.mode == Mode.AUTO
    harness.slam_alive = False
    last_pose_ns = harness.clock.now_ns()
    for _ in range(int(0.5 / CHECK_S)):
        harness.auto(0.2, 0.1)  # the executive, fooled, keeps driving
        harness.advance(CHECK_S)
    zero = _first_zero_after(harness, last_pose_ns)
    assert zero is not None, "the arbiter kept driving without a pose"
    assert zero.msg.mode == Mode.WATCHDOG and "no pose from SLAM" in zero.msg.reason
    assert (zero.stamp_ns - last_pose_ns) / 1e9 <= 0.35
    harness.slam_alive = True  # SLAM back: autonomy resumes
    harness.auto(0.2, 0.1)
    harness.advance(CHECK_S)
    assert harness.latest_motor().msg.mode == Mode.AUTO


def test_tracking_lost_holds_autonomy_to_the_blind_retrace_limits(harness):
    from skills.safety_rules import RETRACE_MAX_SPEED_MPS, RETRACE_MAX_YAW_RATE_RPS

    harness.slam_alive = False
    harness.tracking(m.TrackingStatus.LOST)  # SLAM alive, but lost: it keeps reporting that
    harness.send("cmd/auto", m.VelocityCommand(speed_mps=-0.25, yaw_rate_rps=0.5))
    harness.advance(CHECK_S)
    out = harness.latest_motor().msg
    assert out.mode == Mode.AUTO and out.limited and "blind" in out.reason
    assert out.speed_mps == pytest.approx(-RETRACE_MAX_SPEED_MPS)
    assert out.yaw_rate_rps == pytest.approx(RETRACE_MAX_YAW_RATE_RPS)


def test_a_release_on_the_engage_topic_is_refused_and_counted(harness):
    harness.estop(True)
    harness.send("cmd/estop", m.EStop(engaged=False, reason="a stranger"))
    harness.advance(1.0)
    harness.auto(0.2, 0.0)
    harness.advance(CHECK_S)
    assert harness.latest_motor().msg.mode == Mode.ESTOP
    stats = harness.arbiter.stats()["cmd/estop"]
    assert stats["refused"] == 1 and "cmd/estop/clear" in stats["last_error"]
    harness.estop(False)  # the authorised release
    harness.auto(0.2, 0.0)
    harness.advance(CHECK_S)
    assert harness.latest_motor().msg.mode == Mode.AUTO
