"""SLAM dies (or its clock runs ahead): the arbiter and the bridge stop the robot on their own, with
a fooled executive still commanding. Real processes, real Zenoh, real LCM, live clocks."""

from __future__ import annotations

import subprocess
import time

import pytest

from bus import Node
from bus.wait import wait_for_node
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import FUTURE_STAMP_TOLERANCE_S
from robot.arbiter import ArbiterNode
from robot.bridge import LcmBridge, LcmChannels
from tests.conftest import helper_cmd, python_env
from tests.robot.lcm_kit import LcmCollector, check_lcm_loopback, private_lcm_url


@pytest.fixture
def lcm_url() -> str:
    url = private_lcm_url()
    check_lcm_loopback(url)
    return url


def _fooled_executive(bus) -> Node:
    """cmd/auto at 15 Hz whatever happens: an executive that believes the pose is fresh."""
    node = Node("executive", bus)
    node.every(1.0 / 15.0, lambda: node.publish("cmd/auto", m.VelocityCommand(speed_mps=0.2, source="fooled")),
               name="auto")
    return node


def _slam(endpoint: str, ahead_s: float) -> subprocess.Popen:
    proc = subprocess.Popen(helper_cmd("slam_stub.py", endpoint, str(ahead_s)), env=python_env(),
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def test_killing_slam_zeroes_the_references_within_035_s(bus, endpoint, lcm_url):
    refs = LcmCollector(lcm_url, LcmChannels().motion_ref)
    executive = _fooled_executive(bus)
    arbiter = ArbiterNode(bus)
    bridge = LcmBridge(bus, lcm_url=lcm_url)
    # Its clock is ahead, but within the tolerance: accepted, and judged on receipt.
    slam = _slam(endpoint, FUTURE_STAMP_TOLERANCE_S * 0.8)
    try:
        assert wait_for_node(bus, "slam", 20.0)
        t_moving, moving = refs.wait_for(lambda r: not r.bridge_zero and r.velocity_ref > 0, timeout_s=20.0)
        t_kill = time.monotonic()
        slam.kill()
        t_zero, zero = refs.wait_for(lambda r: r.velocity_ref == 0.0 and r.yaw_rate_ref == 0.0, after=t_kill)
        assert t_zero - t_kill <= 0.35, f"zero {t_zero - t_kill:.3f} s after SLAM died"
        later = refs.wait_for(lambda r: True, after=t_zero + 0.5)[0]
        assert all(r.velocity_ref == 0.0 for t, r in list(refs.items) if t_zero <= t <= later)
    finally:
        slam.kill()
        slam.wait(timeout=5)
        bridge.close()
        arbiter.close()
        executive.close()
        refs.close()


def test_a_slam_whose_clock_is_far_ahead_never_moves_the_robot(bus, endpoint, lcm_url):
    refs = LcmCollector(lcm_url, LcmChannels().motion_ref)
    executive = _fooled_executive(bus)
    arbiter = ArbiterNode(bus)
    bridge = LcmBridge(bus, lcm_url=lcm_url)
    slam = _slam(endpoint, 30.0)
    try:
        assert wait_for_node(bus, "slam", 20.0)
        # Wait until the arbiter has seen 15 future-stamped poses (a second of them)...
        deadline = time.monotonic() + 20.0
        while arbiter.stats().get("slam/pose", {}).get("future_stamp", 0) < 15:
            assert time.monotonic() < deadline, "the poses never arrived"
            refs.wait_for(lambda r: True, after=time.monotonic())  # the next reference: ~67 ms
        t_seen = time.monotonic()
        refs.wait_for(lambda r: True, after=t_seen)
        # ...in all that time, with autonomy commanding 0.2 m/s, nothing moved.
        assert all(r.velocity_ref == 0.0 for _, r in list(refs.items))
        assert arbiter.stats()["slam/pose"]["received"] >= 15
        assert bridge.stats()["slam/pose"]["future_stamp"] >= 1
    finally:
        slam.kill()
        slam.wait(timeout=5)
        bridge.close()
        arbiter.close()
        executive.close()
        refs.close()
