"""Nothing on the bus is trusted: wrong types and future stamps are dropped and counted, skew is
measured, and every node's counters go out on `diagnostics`."""

from __future__ import annotations

import threading

import zenoh

from bus import Node
from bus.node import SKEW_WARN_S, encoding_for
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import topic
from common.clock import FUTURE_STAMP_TOLERANCE_S, WallClock, nanoseconds


class SkewedClock(WallClock):
    """Live time that runs ``offset_s`` ahead of this machine's (another machine's clock)."""

    def __init__(self, offset_s: float) -> None:
        self.offset_ns = nanoseconds(offset_s)

    def now_ns(self) -> int:
        return super().now_ns() + self.offset_ns


def _collect(node: Node, name: str, count: int):
    got: list = []
    done = threading.Event()

    def on(r) -> None:
        got.append(r)
        if len(got) >= count:
            done.set()

    node.subscribe(name, on)
    return got, done


def test_a_message_of_another_type_on_a_topic_is_dropped_and_counted(bus_pair):
    a, b = bus_pair
    sender, receiver = Node("sender", a), Node("receiver", b)
    got, done = _collect(receiver, "executive/command", 1)
    good = sender.publisher("executive/command")
    assert wait_for_match(good)
    # A TrackingStatus on executive/command parses as an OperatorCommand (both are protobuf);
    # only its declared type tells them apart.
    wrong = a.session.declare_publisher(a.key("executive/command"),
                                        encoding=encoding_for(topic("slam/tracking")))
    wrong.put(m.TrackingStatus(state=m.TrackingStatus.LOST).SerializeToString())
    a.session.put(a.key("executive/command"), m.FloorPlane(valid=True).SerializeToString())  # no type
    good.publish(m.OperatorCommand(action=m.OperatorCommand.ABORT, sender="marker"))
    assert done.wait(10)
    assert [r.msg.sender for r in got] == ["marker"]
    stats = receiver.stats()["executive/command"]
    assert stats["wrong_type"] == 2 and stats["received"] == 3 and stats["malformed"] == 0
    assert "sk8o.TrackingStatus" in receiver.stats()["executive/command"]["last_error"] or \
        "sk8o.OperatorCommand" in stats["last_error"]
    wrong.undeclare()
    sender.close(), receiver.close()


def test_a_message_stamped_beyond_the_tolerance_in_the_future_is_dropped(bus_pair):
    a, b = bus_pair
    ahead = Node("slam", a, SkewedClock(30.0))  # a machine whose clock is 30 s ahead
    near = Node("slam-near", a, SkewedClock(FUTURE_STAMP_TOLERANCE_S / 5))
    receiver = Node("arbiter", b)
    got, done = _collect(receiver, "slam/pose", 1)
    far_pub, near_pub = ahead.publisher("slam/pose"), near.publisher("slam/pose")
    assert wait_for_match(far_pub) and wait_for_match(near_pub)
    far_pub.publish(m.SlamPose(source="far"))
    near_pub.publish(m.SlamPose(source="near"))
    assert done.wait(10)
    assert [r.msg.source for r in got] == ["near"]
    stats = receiver.stats()["slam/pose"]
    assert stats["future_stamp"] == 1 and "in the future" in stats["last_error"]
    r = got[0]
    # Freshness is judged on the receiver's clock at receipt, which is before the sender's stamp.
    assert r.received_ns < r.stamp_ns
    skews = receiver.skews()
    assert skews["slam"] > 29.0 and 0 < skews["slam-near"] < FUTURE_STAMP_TOLERANCE_S
    ahead.close(), near.close(), receiver.close()


def test_a_sender_with_a_skewed_clock_gets_a_warning_in_diagnostics_and_the_log(bus_pair):
    a, b = bus_pair
    skew = (SKEW_WARN_S + FUTURE_STAMP_TOLERANCE_S) / 2  # accepted, but worth a warning
    sender = Node("camera", a, SkewedClock(skew))
    receiver = Node("slam", b)
    watcher = Node("watcher", a)
    logs, logged = _collect(watcher, "log", 1)
    got, done = _collect(receiver, "camera/rgbd", 8)
    pub = sender.publisher("camera/rgbd")
    assert wait_for_match(pub)
    for _ in range(8):
        pub.publish(m.RgbdFrame())
    assert done.wait(10)
    d = receiver.diagnostics()
    assert any("clock skew" in w and "'camera'" in w for w in d.warnings)
    assert d.max_abs_skew_s > SKEW_WARN_S
    assert {s.sender for s in d.skews} == {"camera"}
    assert logged.wait(10)
    assert logs[0].msg.level == logs[0].msg.WARNING and "clock skew" in logs[0].msg.message
    # Without skew there is no warning.
    assert not [w for w in Node("quiet", b).diagnostics().warnings]
    sender.close(), receiver.close(), watcher.close()


def test_every_node_publishes_its_counters_on_diagnostics(bus_pair):
    a, b = bus_pair
    sender, receiver, watcher = Node("sender", a), Node("receiver", b), Node("watcher", a)
    got, done = _collect(receiver, "cmd/auto", 1)
    pub = sender.publisher("cmd/auto")
    assert wait_for_match(pub)
    a.session.put(a.key("cmd/auto"), b"\x00")  # no type: dropped
    pub.publish(m.VelocityCommand(speed_mps=0.1))
    assert done.wait(10)
    diags, seen = [], threading.Event()

    def on_diag(r) -> None:
        if r.msg.node == "receiver":
            diags.append(r.msg)
            seen.set()

    watcher.subscribe("diagnostics", on_diag)
    receiver.start_diagnostics(period_s=0.05)
    assert wait_for_match(receiver.publisher("diagnostics"))
    assert seen.wait(10)
    d = diags[-1]
    counters = {t.topic: t for t in d.topics}
    assert counters["cmd/auto"].received == 2 and counters["cmd/auto"].wrong_type == 1
    assert any(w.startswith("cmd/auto: 1 dropped") for w in diags[0].warnings)
    assert d.uptime_s > 0
    sender.close(), receiver.close(), watcher.close()


def test_a_node_on_simulated_time_does_not_judge_live_stamps(bus_pair):
    """An operator's wall-clock command must reach a simulation whose clock starts at zero."""
    from common.clock import SimClock

    a, b = bus_pair
    operator = Node("operator", a)
    sim = Node("executive", b, SimClock(0))
    got, done = _collect(sim, "executive/command", 1)
    pub = operator.publisher("executive/command")
    assert wait_for_match(pub)
    pub.publish(m.OperatorCommand(action=m.OperatorCommand.PAUSE))
    assert done.wait(10)
    assert got[0].received_ns == 0 and sim.stats()["executive/command"]["future_stamp"] == 0
    operator.close(), sim.close()


def test_encoding_is_the_protobuf_full_name():
    assert str(encoding_for(topic("map/grid"))) == "application/protobuf;foxglove.Grid"
    assert isinstance(encoding_for(topic("cmd/motors")), zenoh.Encoding)


def test_one_forged_future_message_does_not_make_a_good_clock_look_skewed(bus_pair):
    a, b = bus_pair
    good, forger = Node("executive", a), Node("executive", a, SkewedClock(30.0))  # same name: a forgery
    receiver = Node("arbiter", b)
    got, done = _collect(receiver, "cmd/auto", 12)
    pub, fake = good.publisher("cmd/auto"), forger.publisher("cmd/auto")
    assert wait_for_match(pub) and wait_for_match(fake)
    for i in range(12):
        pub.publish(m.VelocityCommand(speed_mps=0.01 * i))
        if i == 5:
            fake.publish(m.VelocityCommand(speed_mps=9.0))
    assert done.wait(10)
    assert abs(receiver.skews()["executive"]) < SKEW_WARN_S
    assert not [w for w in receiver.diagnostics().warnings if "clock skew" in w]
    assert receiver.stats()["cmd/auto"]["future_stamp"] == 1
    good.close(), forger.close(), receiver.close()
