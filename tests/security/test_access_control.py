"""Mutual TLS and the shipped access-control policy, on a real router with real client sessions.

"Never arrives" is proven without sleeping: after a forbidden publication the same session sends an
allowed marker over the same link (same priority, reliable, so in order); once the marker is in,
the forbidden message would have been delivered before it. The control test runs the same traffic
through a router without the policy and sees it all arrive.
"""

from __future__ import annotations

import pytest
from foxglove_schemas_protobuf.Grid_pb2 import Grid

from bus import Bus
from bus.node import BusOpenError
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from robot.arbiter import ArbiterNode, Mode
from tests.security.conftest import TIMEOUT_S, Inbox

WATCHED = ["cmd/motors", "map/grid", "executive/command", "cmd/manual", "cmd/estop", "cmd/estop/clear"]


def motors() -> m.MotorCommand:
    return m.MotorCommand(speed_mps=0.2, yaw_rate_rps=0.0, mode=int(Mode.AUTO), reason="test")


def command(reason: str = "test") -> m.OperatorCommand:
    return m.OperatorCommand(action=m.OperatorCommand.PAUSE, reason=reason, sender="test")


def manual() -> m.VelocityCommand:
    return m.VelocityCommand(speed_mps=0.25, yaw_rate_rps=0.0, source="joystick", active=True)


def release() -> m.EStop:
    return m.EStop(engaged=False, reason="")


def engage(reason: str = "marker") -> m.EStop:
    return m.EStop(engaged=True, reason=reason)


def send(node, topic: str, msg, must_match: bool = True) -> None:
    pub = node.publisher(topic)
    if must_match:
        assert wait_for_match(pub, TIMEOUT_S), f"{node.name}: no subscriber of {topic} visible"
    pub.publish(msg)


def test_the_robot_publishes_motors_and_map_to_the_operator(router):
    operator = router.node("operator", "viewer")
    inbox = Inbox(operator, ["cmd/motors", "map/grid"])
    robot = router.node("robot", "arbiter")
    send(robot, "cmd/motors", motors())
    send(robot, "map/grid", Grid(column_count=2, cell_stride=4, row_stride=8, data=bytes(16)))
    assert inbox.wait("cmd/motors") and inbox.wait("map/grid")
    assert inbox.got["cmd/motors"][0].msg.speed_mps == pytest.approx(0.2)
    assert inbox.got["cmd/motors"][0].sender == "arbiter"


def test_the_operator_commands_the_mission_but_cannot_drive_the_motors_or_replace_the_map(router):
    inbox = Inbox(router.node("robot", "executive"), WATCHED)
    operator = router.node("operator")
    send(operator, "cmd/motors", motors())  # the operator learns of the subscriber: it does send
    send(operator, "map/grid", Grid(column_count=1, cell_stride=4, row_stride=4, data=bytes(4)))
    send(operator, "executive/command", command("marker"))
    assert inbox.wait("executive/command"), "the operator's allowed command did not arrive"
    assert inbox.got["executive/command"][0].msg.reason == "marker"
    assert inbox.topics() == {"executive/command"}, "a forbidden publication got through"


def test_a_stranger_of_the_same_ca_may_only_engage_the_estop(router):
    inbox = Inbox(router.node("robot", "arbiter"), WATCHED)
    stranger = router.node("stranger")
    for topic, msg in (("cmd/estop/clear", release()), ("cmd/manual", manual()),
                       ("executive/command", command()), ("cmd/motors", motors())):
        send(stranger, topic, msg, must_match=False)  # the policy even hides the subscribers
    send(stranger, "cmd/estop", engage())
    assert inbox.wait("cmd/estop"), "anyone authenticated may engage the e-stop"
    assert inbox.topics() == {"cmd/estop"}


def test_control_without_the_policy_the_same_traffic_arrives(open_router_without_acl):
    router = open_router_without_acl
    inbox = Inbox(router.node("robot", "arbiter"), WATCHED)
    stranger = router.node("stranger")
    for topic, msg in (("cmd/estop/clear", release()), ("cmd/manual", manual()),
                       ("executive/command", command()), ("cmd/estop", engage())):
        send(stranger, topic, msg)
    assert inbox.wait("cmd/estop")
    assert inbox.topics() == {"cmd/estop/clear", "cmd/manual", "executive/command", "cmd/estop"}


def test_only_the_safety_officer_and_the_robot_release_the_estop_and_the_arbiter_obeys(router):
    arbiter = ArbiterNode(router.node("robot", "bridge").bus, run_timer=False)
    router.nodes.append(arbiter)
    operator, stranger = router.node("operator"), router.node("stranger")
    officer = router.node("safety-officer")
    # Anyone authenticated may stop the robot.
    send(stranger, "cmd/estop", engage("stranger stops"))
    assert arbiter.wait_received("cmd/estop", 1, TIMEOUT_S) and arbiter.core.estop_engaged
    # Neither a stranger on the release topic nor the operator may release; a release on cmd/estop is
    # refused by the arbiter itself. Each attempt is followed by an allowed marker on cmd/estop.
    send(stranger, "cmd/estop/clear", release(), must_match=False)
    send(stranger, "cmd/estop", engage())
    send(operator, "cmd/estop/clear", release(), must_match=False)
    send(operator, "cmd/estop", release())  # arrives, and is refused by the arbiter
    send(operator, "cmd/estop", engage())
    assert arbiter.wait_received("cmd/estop", 2 + 2, TIMEOUT_S)
    assert arbiter._received["cmd/estop/clear"] == 0
    assert arbiter.core.estop_engaged
    assert arbiter.step().mode == Mode.ESTOP
    # The safety officer's release is the one that counts.
    send(officer, "cmd/estop/clear", release())
    assert arbiter.wait_received("cmd/estop/clear", 1, TIMEOUT_S)
    assert not arbiter.core.estop_engaged


def test_the_robot_releases_the_estop_from_its_joystick_path(router):
    arbiter = ArbiterNode(router.node("robot", "arbiter-host").bus, run_timer=False)
    router.nodes.append(arbiter)
    bridge = router.node("robot", "bridge")
    send(bridge, "cmd/estop", engage("joystick B"))
    assert arbiter.wait_received("cmd/estop", 1, TIMEOUT_S) and arbiter.core.estop_engaged
    send(bridge, "cmd/estop/clear", release())
    assert arbiter.wait_received("cmd/estop/clear", 1, TIMEOUT_S) and not arbiter.core.estop_engaged


@pytest.mark.parametrize("identity,tls", [
    ("robot", {"mtls": False, "certificate": None, "private_key": None}),  # no client certificate
    ("rogue", {}),  # the robot's name, signed by another CA
], ids=["no-client-certificate", "robot-name-from-another-ca"])
def test_without_a_certificate_of_the_ca_a_session_cannot_connect(router, identity, tls):
    config = router.client_config(identity, **tls)
    with pytest.raises(BusOpenError, match="cannot open the Zenoh session"):
        router.buses.append(Bus(config))
