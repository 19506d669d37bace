"""On live time a decision follows its camera frame at once: the executive ticks on a new pose, the
arbiter passes a new cmd/auto on, each carrying the frame's stamp (not at their next timer period)."""

from __future__ import annotations

import threading

from bus import Node
from bus_schemas import sk8o_msgs_pb2 as m
from executive.mission import load_mission_text
from executive.node import ExecutiveNode
from robot.arbiter import ArbiterNode
from tests.executive.harness import TEST_MISSION

SLOW_HZ = 0.1  # a 10 s timer period: anything sooner than that was not the timer


def _first(node: Node, topic: str, predicate) -> tuple[threading.Event, list]:
    hit, got = threading.Event(), []

    def on(r) -> None:
        if predicate(r.msg) and not hit.is_set():
            got.append(r.msg)
            hit.set()

    node.subscribe(topic, on)
    return hit, got


def test_the_executive_ticks_on_a_new_pose_and_stamps_the_command_with_its_frame(bus_pair):
    a, b = bus_pair
    exe = ExecutiveNode(load_mission_text(TEST_MISSION, "harness.yaml"), bus=a, rate_hz=SLOW_HZ)
    slam, watch = Node("slam", b), Node("observer", b)
    try:
        frame_ns = slam.clock.now_ns() - 20_000_000
        hit, got = _first(watch, "cmd/auto", lambda c: c.frame_stamp.ToNanoseconds() == frame_ns)
        exe.start()
        pose = m.SlamPose(source="slam")
        pose.timestamp.FromNanoseconds(frame_ns)
        pose.robot.x_m = 0.5
        for _ in range(20):  # until the executive's subscription matches; the first one that lands ticks
            slam.publish("slam/pose", pose, frame_ns)
            if hit.wait(0.25):
                break
        assert hit.is_set(), "no cmd/auto carrying the pose's frame stamp within 5 s (timer period 10 s)"
    finally:
        for n in (exe, slam, watch):
            n.close()


def test_the_arbiter_passes_a_new_auto_command_on_at_once_with_its_frame_stamp(bus_pair):
    a, b = bus_pair
    arbiter = ArbiterNode(a, rate_hz=SLOW_HZ, pose_timeout_s=None)
    exe, watch = Node("executive", b), Node("observer", b)
    try:
        frame_ns = exe.clock.now_ns() - 30_000_000
        hit, got = _first(watch, "cmd/motors", lambda c: c.frame_stamp.ToNanoseconds() == frame_ns)
        cmd = m.VelocityCommand(speed_mps=0.1, source="test")
        cmd.frame_stamp.FromNanoseconds(frame_ns)
        for _ in range(20):
            cmd.timestamp.FromNanoseconds(exe.clock.now_ns())
            exe.publish("cmd/auto", cmd)
            if hit.wait(0.25):
                break
        assert hit.is_set(), "no cmd/motors carrying the command's frame stamp within 5 s (period 10 s)"
        assert got[0].mode == m.MotorCommand.AUTO and got[0].speed_mps == 0.1
    finally:
        for n in (arbiter, exe, watch):
            n.close()
