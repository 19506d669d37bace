"""The arbiter node over real Zenoh sessions, driven by a simulated clock (no sleeps)."""

import queue

import pytest

from bus import Bus, Node, SimClock
from bus.clock import nanoseconds
from bus_schemas import sk8o_msgs_pb2 as m
from robot.arbiter import ArbiterLimits, ArbiterNode, Mode

TIMEOUT_S = 5.0


class Harness:
    """A test-side node that talks to an arbiter node and collects `cmd/motors`."""

    def __init__(self, robot_bus: Bus, test_bus: Bus, **settings) -> None:
        self.clock = SimClock(nanoseconds(100.0))
        self.arbiter = ArbiterNode(robot_bus, self.clock, **settings)
        self.node = Node("arbiter-test", test_bus, self.clock)
        self.motors: queue.Queue = queue.Queue()
        self.node.subscribe("cmd/motors", lambda r: self.motors.put(r))
        self.sent = {"cmd/auto": 0, "cmd/manual": 0, "cmd/estop": 0}
        self._wait_until_connected()

    def _wait_until_connected(self) -> None:
        for name in ("cmd/auto", "cmd/manual", "cmd/estop"):
            pub = self.node.publisher(name)
            assert _wait_for(pub.matching), f"no subscriber matched {name}"
        assert _wait_for(self.arbiter.publisher("cmd/motors").matching)

    def send(self, name: str, msg) -> None:
        self.node.publish(name, msg)
        self.sent[name] += 1
        assert self.arbiter.wait_received(name, self.sent[name], TIMEOUT_S), f"{name} not received"

    def auto(self, speed_mps: float, yaw_rate_rps: float) -> None:
        self.send("cmd/auto", m.VelocityCommand(speed_mps=speed_mps, yaw_rate_rps=yaw_rate_rps,
                                                source="test"))

    def manual(self, speed_mps: float, yaw_rate_rps: float, active: bool = True) -> None:
        self.send("cmd/manual", m.VelocityCommand(speed_mps=speed_mps, yaw_rate_rps=yaw_rate_rps,
                                                  source="joystick", active=active))

    def estop(self, engaged: bool) -> None:
        self.send("cmd/estop", m.EStop(engaged=engaged, reason="test stop" if engaged else ""))

    def advance(self, dt_s: float) -> None:
        """Move the clock one check period and wait until the node has stepped once more."""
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
