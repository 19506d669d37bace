"""`OffsetWallClock` and `sk8o node NAME --clock-offset S`: a node whose clock runs off the machine's,
judged by the others exactly like a node on a machine with a skewed clock."""

from __future__ import annotations

import math
import subprocess
import sys
import threading
import time

import pytest

from bus import Node, SimClock
from bus.wait import wait_for_match, wait_for_node
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import FUTURE_STAMP_TOLERANCE_S, OffsetWallClock, WallClock
from sk8o.cli import build_parser
from sk8o.commands.node import NODES
from tests.conftest import python_env


def test_the_offset_clock_is_live_time_shifted_by_the_offset():
    clock = OffsetWallClock(2.5)
    assert isinstance(clock, WallClock)  # a live clock: nodes on it judge stamps
    ahead_s = (clock.now_ns() - time.time_ns()) / 1e9
    assert 2.45 < ahead_s < 2.55
    behind = OffsetWallClock(-1.0)
    assert -1.05 < (behind.now_ns() - time.time_ns()) / 1e9 < -0.95
    # It waits on its own time: a deadline 50 ms ahead of it is 50 ms of real time away.
    t0 = time.monotonic()
    assert clock.wait_until(clock.now_ns() + 50_000_000, threading.Event())
    assert 0.04 <= time.monotonic() - t0 < 0.5
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError):
            OffsetWallClock(bad)


def _collect(node: Node, name: str):
    got, arrived = [], threading.Event()

    def on(r) -> None:
        got.append(r)
        arrived.set()

    node.subscribe(name, on)
    return got, arrived


@pytest.mark.parametrize("offset_s, accepted", [(0.3, True), (-0.3, True), (2.0, False)])
def test_receivers_accept_a_skew_within_the_tolerance_and_drop_one_beyond(bus_pair, offset_s, accepted):
    a, b = bus_pair
    skewed = Node("skewed", a, clock=OffsetWallClock(offset_s))
    receiver = Node("receiver", b)
    got, arrived = _collect(receiver, "cmd/auto")
    pub = skewed.publisher("cmd/auto")
    assert wait_for_match(pub)
    for _ in range(5):
        pub.publish(m.VelocityCommand(speed_mps=0.1))
    marker = Node("marker", a)
    marker.publish("cmd/auto", m.VelocityCommand(source="marker"))
    deadline = time.monotonic() + 10
    while receiver.stats().get("cmd/auto", {}).get("received", 0) < 6 and time.monotonic() < deadline:
        arrived.wait(0.05)
        arrived.clear()
    stats = receiver.stats()["cmd/auto"]
    assert stats["received"] == 6
    skewed_got = [r for r in got if r.sender == "skewed"]
    if accepted:
        assert len(skewed_got) == 5 and stats["future_stamp"] == 0
        assert abs(receiver.skews()["skewed"] - offset_s) < 0.2
    else:
        assert skewed_got == [] and stats["future_stamp"] == 5
        assert offset_s > FUTURE_STAMP_TOLERANCE_S
    for n in (marker, receiver, skewed):
        n.close()


@pytest.mark.parametrize("kind", sorted(NODES))
def test_every_node_kind_takes_clock_offset(kind):
    extra = ["missions/reach_goal.yaml"] if kind == "executive" else []
    args = build_parser().parse_args(["node", kind, *extra, "--clock-offset", "-1.5"])
    assert args.clock_offset == -1.5
    assert build_parser().parse_args(["node", kind, *extra]).clock_offset == 0.0
    help_text = subprocess.run([sys.executable, "-m", "sk8o.cli", "node", kind, "--help"], env=python_env(),
                               capture_output=True, text=True, timeout=60).stdout
    assert "--clock-offset S" in help_text and "off the machine's" in " ".join(help_text.split())


def test_the_clock_the_option_makes():
    from sk8o.commands.node import _clock

    args = build_parser().parse_args(["node", "slam", "--clock-offset", "0.4"])
    clock = _clock(args)
    assert isinstance(clock, OffsetWallClock) and clock.offset_s == 0.4
    assert _clock(build_parser().parse_args(["node", "slam"])) is None  # the machine's clock
    with pytest.raises(SystemExit):
        _clock(build_parser().parse_args(["node", "slam", "--clock-offset", "nan"]))


@pytest.mark.parametrize("argv", [["node", "sim", "--lockstep", "--clock-offset", "1"],
                                  ["node", "bridge", "--clock-offset", "1"]])
def test_nodes_without_a_live_clock_of_their_own_refuse_an_offset(argv):
    r = subprocess.run([sys.executable, "-m", "sk8o.cli", *argv, "--no-scouting"], env=python_env(),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--clock-offset" in r.stderr


def test_a_node_process_stamps_on_its_offset_clock(bus, endpoint):
    """`sk8o node arbiter --clock-offset 2`: its cmd/motors carry stamps 2 s ahead of this machine."""
    probe = Node("probe", bus, clock=SimClock())  # simulated time: it does not judge stamps
    got, arrived = _collect(probe, "cmd/motors")
    proc = subprocess.Popen([sys.executable, "-m", "sk8o.cli", "node", "arbiter", "--clock-offset", "2",
                             "--connect", endpoint, "--no-scouting"], env=python_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for_node(bus, "arbiter", 30.0)
        assert arrived.wait(10.0)
        r = got[-1]
        ahead_s = (r.stamp_ns - time.time_ns()) / 1e9
        assert 1.7 < ahead_s < 2.1
        assert abs(r.msg.timestamp.ToNanoseconds() - r.stamp_ns) < 1_000_000  # the message says the same
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=20)
        probe.close()
    assert proc.returncode == 0 and "Traceback" not in err
