"""Typed publish/subscribe over real, isolated Zenoh sessions."""

from __future__ import annotations

import subprocess
import threading

from bus import Bus, BusConfig, Node, free_tcp_endpoint
from bus.node import encoding_for
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import topic
from tests.conftest import helper_cmd, python_env


def _collector(node: Node, topic: str, expected: int):
    got: list = []
    done = threading.Event()

    def on_msg(r) -> None:
        got.append(r)
        if len(got) >= expected:
            done.set()

    node.subscribe(topic, on_msg)
    return got, done


def test_message_from_another_process_arrives_typed_and_in_order(bus):
    node = Node("listener", bus)
    got, done = _collector(node, "executive/status", 20)
    endpoint = bus.config.listen[0]
    proc = subprocess.Popen(helper_cmd("publish_poses.py", endpoint, "20"), env=python_env())
    assert done.wait(30), f"only {len(got)} of 20 messages arrived"
    assert proc.wait(30) == 0
    assert all(isinstance(r.msg, m.MissionStatus) for r in got)
    assert [r.msg.tick for r in got] == list(range(20))
    assert [r.seq for r in got] == list(range(1, 21))
    assert {r.sender for r in got} == {"pose-publisher"}
    assert got[0].msg.mission == "from-child"
    node.close()


def test_malformed_payload_is_counted_and_dropped_while_good_messages_flow(bus_pair):
    a, b = bus_pair
    sender, receiver = Node("sender", a), Node("receiver", b)
    got, done = _collector(receiver, "cmd/auto", 2)
    pub = sender.publisher("cmd/auto")
    assert wait_for_match(pub)
    pub.publish(m.VelocityCommand(speed_mps=0.1))
    # Declared as the topic's type, so it reaches the decoder (an undeclared type is dropped earlier).
    a.session.put(a.key("cmd/auto"), b"\xff\xff\xff not protobuf", encoding=encoding_for(topic("cmd/auto")))
    pub.publish(m.VelocityCommand(speed_mps=0.2))
    assert done.wait(10)
    assert [r.msg.speed_mps for r in got] == [0.1, 0.2]
    stats = receiver.stats()["cmd/auto"]
    assert stats["malformed"] == 1 and stats["received"] == 3
    assert "malformed" in stats["last_error"]
    sender.close(), receiver.close()


def test_exception_in_callback_is_counted_and_the_subscription_keeps_working(bus_pair):
    a, b = bus_pair
    sender, receiver = Node("sender", a), Node("receiver", b)
    seen: list[float] = []
    done = threading.Event()

    def fragile(r) -> None:
        if r.msg.speed_mps < 0:
            raise RuntimeError("negative speed")
        seen.append(r.msg.speed_mps)
        if len(seen) == 2:
            done.set()

    receiver.subscribe("cmd/auto", fragile)
    pub = sender.publisher("cmd/auto")
    assert wait_for_match(pub)
    for v in (0.1, -1.0, 0.2):
        pub.publish(m.VelocityCommand(speed_mps=v))
    assert done.wait(10)
    assert seen == [0.1, 0.2]
    assert receiver.stats()["cmd/auto"]["callback_errors"] == 1
    sender.close(), receiver.close()


def test_latest_reader_returns_newest_and_keeps_last_good_value(bus_pair):
    a, b = bus_pair
    sender, receiver = Node("sender", a), Node("receiver", b)
    reader = receiver.latest("slam/pose")
    got, done = _collector(receiver, "slam/pose", 3)  # tells us when all three have arrived
    pub = sender.publisher("slam/pose")
    assert wait_for_match(pub)
    for yaw in (0.1, 0.2, 0.3):
        pub.publish(m.SlamPose(yaw_rad=yaw))
    assert done.wait(10)
    assert reader.get().msg.yaw_rad == 0.3
    a.session.put(a.key("slam/pose"), b"\x08\x96", encoding=encoding_for(topic("slam/pose")))  # truncated varint
    got2, done2 = _collector(receiver, "slam/tracking", 1)
    tracking = sender.publisher("slam/tracking")
    assert wait_for_match(tracking)
    tracking.publish(m.TrackingStatus(state=m.TrackingStatus.OK))
    assert done2.wait(10)
    assert reader.get().msg.yaw_rad == 0.3
    sender.close(), receiver.close()


def test_two_isolated_sessions_do_not_see_each_other():
    ep1, ep2 = free_tcp_endpoint(), free_tcp_endpoint()
    buses = [Bus(BusConfig.isolated(listen=ep1)), Bus(BusConfig.isolated(connect=ep1)),
             Bus(BusConfig.isolated(listen=ep2)), Bus(BusConfig.isolated(connect=ep2))]
    n1a, n1b, n2a, n2b = (Node(f"n{i}", b) for i, b in enumerate(buses))
    got1, done1 = _collector(n1b, "cmd/auto", 1)
    got2, _ = _collector(n2b, "cmd/auto", 1)
    p1 = n1a.publisher("cmd/auto")
    p2 = n2a.publisher("cmd/manual")  # a second publisher on the other bus keeps it busy
    assert wait_for_match(p1)
    p1.publish(m.VelocityCommand(speed_mps=0.05, source="bus1"))
    assert done1.wait(10)
    # Bus 2 has a matching subscriber on its own session only: bus 1's publisher never matched it.
    n2a_pub = n2a.publisher("cmd/auto")
    assert wait_for_match(n2a_pub)
    n2a_pub.publish(m.VelocityCommand(speed_mps=0.07, source="bus2"))
    sentinel, sdone = _collector(n2b, "cmd/manual", 1)
    assert wait_for_match(p2)
    p2.publish(m.VelocityCommand(source="sentinel"))
    assert sdone.wait(10)
    assert [r.msg.source for r in got1] == ["bus1"]
    assert [r.msg.source for r in got2] == ["bus2"]
    for n in (n1a, n1b, n2a, n2b):
        n.close()
    for b in buses:
        b.close()


def test_publishing_the_wrong_type_is_refused(bus):
    node = Node("typed", bus)
    try:
        node.publish("cmd/auto", m.SlamPose())
    except TypeError as exc:
        assert "sk8o.VelocityCommand" in str(exc)
    else:
        raise AssertionError("wrong message type was published")
    node.close()
