"""LCM bridge: scaling, its own zeroing, and the LCM traffic an independent subscriber and lcm-logger see."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import lcm
import pytest

from bus import Node
from bus.wait import wait_for_match, wait_for_node
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.lcm_gen.sk8o_lcm import joystick_t, motion_ref_t, robot_state_t
from common.recording import McapRecordingWriter
from robot.arbiter import ArbiterNode
from robot.bridge import (
    BridgeCore,
    JoystickScale,
    LcmBridge,
    LcmChannels,
    ReferenceScale,
    ScaleConfigError,
    joystick_to_manual,
    state_to_msg,
)
from tests.conftest import python_env
from tests.robot.lcm_kit import LcmCollector, check_lcm_loopback, private_lcm_url

STUB = Path(__file__).with_name("executive_stub.py")
CH = LcmChannels()
MS = 1_000_000


@pytest.fixture
def lcm_url() -> str:
    url = private_lcm_url()
    check_lcm_loopback(url)
    return url


@pytest.fixture
def refs(lcm_url):
    c = LcmCollector(lcm_url, CH.motion_ref)
    yield c
    c.close()


def live_slam(bus) -> Node:
    """A SLAM stand-in: a pose at 15 Hz, as a tracking SLAM publishes (the arbiter and the bridge need it)."""
    slam = Node("slam", bus)
    slam.every(1.0 / 15.0, lambda: slam.publish("slam/pose", m.SlamPose(source="test")), name="pose")
    return slam


def zero_reason(bridge: LcmBridge) -> str:
    return bridge.last_sent.reason if bridge.last_sent is not None else ""


def motors_publisher(node: Node, speed_mps: float, yaw_rate_rps: float, mode=m.MotorCommand.AUTO) -> None:
    def tick() -> None:
        node.publish("cmd/motors", m.MotorCommand(speed_mps=speed_mps, yaw_rate_rps=yaw_rate_rps, mode=mode))

    node.every(1.0 / 15.0, tick, name="motors")


# --- pure parts ----------------------------------------------------------------------------------
def test_thesis_scale_maps_limits_to_robot_units():
    scale = ReferenceScale()
    v, w, clipped = scale.to_robot(0.25, math.radians(30.0))
    assert (v, w, clipped) == (pytest.approx(8.0), pytest.approx(1.0), False)
    v, w, _ = scale.to_robot(-0.125, -math.radians(15.0))
    assert (v, w) == (pytest.approx(-4.0), pytest.approx(-0.5))
    assert scale.to_si(8.0, 1.0) == (pytest.approx(0.25), pytest.approx(math.radians(30.0)))


def test_references_beyond_the_robot_limits_are_clipped_and_nan_becomes_zero():
    scale = ReferenceScale()
    assert scale.to_robot(1.0, -2.0) == (8.0, -1.0, True)
    assert scale.to_robot(float("nan"), 0.1) == (0.0, 0.0, True)


@pytest.mark.parametrize("bad, message", [
    ({"velocity_ref": -8}, "velocity_ref"),
    ({"velocity_mps": 0}, "velocity_mps"),
    ({"yaw_rate_dps": float("nan")}, "yaw_rate_dps"),
    ({"yaw_rate_dps": 0.52}, "outside"),  # radians written where degrees belong
    ({"velocity_ref": "8"}, "must be a number"),
    ({"velocity_ref": True}, "must be a number"),
    ({"velocty_ref": 8}, "unknown scale setting"),
    ([8, 0.25], "must be a mapping"),
])
def test_malformed_or_out_of_range_scale_is_refused(bad, message):
    with pytest.raises(ScaleConfigError, match=message):
        ReferenceScale.from_dict(bad)


def test_bridge_refuses_to_start_with_a_bad_scale(lcm_url):
    with pytest.raises(ScaleConfigError):
        LcmBridge(lcm_url=lcm_url, scale=ReferenceScale.from_dict({"max_velocity_ref": -1}))


def test_core_zeroes_when_cmd_motors_goes_silent():
    core = BridgeCore(silence_s=0.3, pose_timeout_s=None)
    assert core.reference(0).bridge_zero  # nothing yet
    core.on_motors(0.25, 0.0, m.MotorCommand.AUTO, 0)
    assert core.reference(300 * MS).velocity_ref == pytest.approx(8.0)
    late = core.reference(301 * MS)
    assert late.bridge_zero and late.velocity_ref == 0.0 and "no cmd/motors" in late.reason


def test_core_zeroes_while_a_watched_node_is_gone_and_resumes_when_it_is_back():
    core = BridgeCore(pose_timeout_s=None)
    core.on_motors(0.1, 0.1, m.MotorCommand.AUTO, 0)
    core.on_node_gone("executive")
    gone = core.reference(10 * MS)
    assert gone.bridge_zero and "executive" in gone.reason
    core.on_node_back("executive")
    assert not core.reference(10 * MS).bridge_zero


def test_core_zeroes_autonomy_when_the_pose_source_goes_silent_but_not_the_joystick():
    core = BridgeCore(silence_s=0.3, pose_timeout_s=0.3)
    core.on_motors(0.25, 0.0, m.MotorCommand.AUTO, 0)
    first = core.reference(0)
    assert first.bridge_zero and first.reason == "no pose from SLAM yet"
    core.on_pose_source(0)
    assert core.reference(0).velocity_ref == pytest.approx(8.0)
    for t in (100, 200, 300, 400):  # the arbiter (fooled, or dead with a stuck publisher) keeps sending
        core.on_motors(0.25, 0.0, m.MotorCommand.AUTO, t * MS)
    assert not core.reference(300 * MS).bridge_zero
    late = core.reference(301 * MS)
    assert late.bridge_zero and late.velocity_ref == 0.0 and "no pose from SLAM for 0.30 s" in late.reason
    core.on_motors(0.25, 0.0, m.MotorCommand.MANUAL, 400 * MS)  # the joystick needs no SLAM
    assert core.reference(400 * MS).velocity_ref == pytest.approx(8.0)


def test_joystick_axes_scale_to_manual_limits_and_deadman_is_active():
    js = joystick_t()
    js.velocity_axis, js.yaw_axis, js.deadman = 0.5, -2.0, True
    cmd = joystick_to_manual(js, JoystickScale())
    assert cmd.active and cmd.source == "joystick"
    assert (cmd.speed_mps, cmd.yaw_rate_rps) == (pytest.approx(0.125), pytest.approx(-math.radians(30.0)))
    js.velocity_axis, js.deadman = 0.01, False
    released = joystick_to_manual(js, JoystickScale())
    assert not released.active and released.speed_mps == 0.0


# --- over LCM ------------------------------------------------------------------------------------
def board_state(velocity_measured: float, yaw_rate_measured: float, odometry_valid: bool = True) -> robot_state_t:
    st = robot_state_t()
    st.utime, st.battery_v, st.balancing, st.balance_mode = 5_000_000, 24.6, True, "balancing"
    st.velocity_measured, st.yaw_rate_measured, st.odometry_valid = velocity_measured, yaw_rate_measured, odometry_valid
    return st


def test_measured_motion_converts_to_si_with_the_motion_reference_factors():
    msg = state_to_msg(robot_state_t.decode(board_state(4.0, -0.5).encode()))
    assert msg.odometry_valid
    assert (msg.measured_speed_mps, msg.measured_yaw_rate_rps) == (pytest.approx(0.125),
                                                                   pytest.approx(-math.radians(15.0)))
    custom = ReferenceScale(velocity_ref=10.0, velocity_mps=0.5, yaw_rate_ref=2.0, yaw_rate_dps=45.0)
    msg = state_to_msg(board_state(10.0, 2.0), custom)
    assert msg.measured_speed_mps == pytest.approx(0.5)
    assert msg.measured_yaw_rate_rps == pytest.approx(math.radians(45.0))


@pytest.mark.parametrize("velocity, yaw_rate, valid", [(4.0, 0.5, False), (math.nan, 0.5, True),
                                                       (4.0, math.inf, True)])
def test_measured_motion_without_valid_odometry_stays_zero(velocity, yaw_rate, valid):
    msg = state_to_msg(board_state(velocity, yaw_rate, valid))
    assert not msg.odometry_valid
    assert (msg.measured_speed_mps, msg.measured_yaw_rate_rps) == (0.0, 0.0)
    assert msg.balancing and msg.battery_v == pytest.approx(24.6, rel=1e-6)


def test_scaled_references_reach_an_independent_subscriber_and_lcm_logger(bus_pair, lcm_url, refs, tmp_path):
    bus_a, bus_b = bus_pair
    log_path = tmp_path / "bridge.lcmlog"
    logger = subprocess.Popen([str(Path(lcm.LCM_BIN_DIR) / "lcm-logger"), f"--lcm-url={lcm_url}", "-q", "-f",
                               "--flush-interval=20", "-c", CH.motion_ref, str(log_path)])
    sender = Node("arbiter", bus_a)  # stands in for the arbiter
    slam = live_slam(bus_a)
    bridge = LcmBridge(bus_b, lcm_url=lcm_url)
    try:
        wait_for_match(sender.publisher("cmd/motors"))
        motors_publisher(sender, 0.125, -math.radians(15.0))
        _, msg = refs.wait_for(lambda r: not r.bridge_zero)
        assert (msg.velocity_ref, msg.yaw_rate_ref) == (pytest.approx(4.0), pytest.approx(-0.5))
        assert msg.mode == m.MotorCommand.AUTO
        t_first = refs.items[0][0]
        refs.wait_for(lambda r: True, after=t_first + 0.5)  # still streaming half a second later
        seqs = [r.seq for _, r in refs.items]
        assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)
        sender.close()
        t_close = time.monotonic()
        bridge.close()
        _, last = refs.wait_for(lambda r: r.bridge_zero, after=t_close)  # the bridge's last word
        assert last.velocity_ref == 0.0 and last.yaw_rate_ref == 0.0
    finally:
        bridge.close()
        sender.close()
        slam.close()
        logger.send_signal(signal.SIGINT)
        logger.wait(timeout=5)
    events = [e for e in lcm.EventLog(str(log_path), "r") if e.channel == CH.motion_ref]
    logged = [motion_ref_t.decode(e.data) for e in events]
    moving = [r for r in logged if not r.bridge_zero]
    assert moving, f"lcm-logger recorded {len(logged)} references, none moving"
    assert all(r.velocity_ref == pytest.approx(4.0) and r.yaw_rate_ref == pytest.approx(-0.5) for r in moving)


def test_bus_silence_makes_the_bridge_send_zero_itself(bus_pair, lcm_url, refs):
    bus_a, bus_b = bus_pair
    sender = Node("arbiter", bus_a)  # stands in for the arbiter
    slam = live_slam(bus_a)
    bridge = LcmBridge(bus_b, lcm_url=lcm_url, silence_s=0.3)
    try:
        wait_for_match(sender.publisher("cmd/motors"))
        sender.publish("cmd/motors", m.MotorCommand(speed_mps=0.1, mode=m.MotorCommand.AUTO))
        t_moving, _ = refs.wait_for(lambda r: not r.bridge_zero)
        t_zero, zero = refs.wait_for(lambda r: r.bridge_zero, after=t_moving)
        assert zero.velocity_ref == 0.0
        assert 0.2 < t_zero - t_moving < 1.0  # silence_s after the last command, not before
        assert "no cmd/motors" in zero_reason(bridge)
    finally:
        bridge.close()
        sender.close()
        slam.close()


def test_joystick_lcm_overrides_autonomy_through_the_arbiter(bus_pair, lcm_url, refs):
    bus_a, bus_b = bus_pair
    autonomy = Node("autonomy-test", bus_a)
    slam = live_slam(bus_a)
    arbiter = ArbiterNode(bus_b, manual_hold_s=0.3)
    bridge = LcmBridge(bus_b, lcm_url=lcm_url, watch=("arbiter",))
    pad = lcm.LCM(lcm_url)
    stop_pad = threading.Event()
    try:
        wait_for_match(autonomy.publisher("cmd/auto"))
        autonomy.every(1.0 / 15.0, lambda: autonomy.publish(
            "cmd/auto", m.VelocityCommand(speed_mps=0.2, yaw_rate_rps=0.0, source="test")), name="auto")
        t_auto, auto = refs.wait_for(lambda r: r.mode == m.MotorCommand.AUTO)
        assert auto.velocity_ref == pytest.approx(0.2 * 32.0)

        def hold_stick() -> None:
            js = joystick_t()
            js.velocity_axis, js.yaw_axis, js.deadman = -0.5, 0.25, True
            while not stop_pad.wait(0.05):
                pad.publish(CH.joystick, js.encode())

        threading.Thread(target=hold_stick, daemon=True).start()
        _, manual = refs.wait_for(lambda r: r.mode == m.MotorCommand.MANUAL, after=t_auto)
        assert (manual.velocity_ref, manual.yaw_rate_ref) == (pytest.approx(-4.0), pytest.approx(0.25))
        stop_pad.set()
        t_manual = refs.items[-1][0]
        refs.wait_for(lambda r: r.mode == m.MotorCommand.AUTO, after=t_manual)  # hands back after the hold
    finally:
        stop_pad.set()
        bridge.close()
        arbiter.close()
        autonomy.close()
        slam.close()


def test_robot_state_lcm_arrives_on_robot_state(bus_pair, lcm_url):
    bus_a, bus_b = bus_pair
    listener = Node("state-listener", bus_a)
    got, arrived = [], threading.Event()
    listener.subscribe("robot/state", lambda r: (got.append(r.msg), arrived.set()))
    bridge = LcmBridge(bus_b, lcm_url=lcm_url)
    board = lcm.LCM(lcm_url)
    try:
        wait_for_match(bridge.publisher("robot/state"))
        board.publish(CH.robot_state, board_state(-4.0, 1.0).encode())  # backing at 0.125 m/s, turning left
        assert arrived.wait(5.0)
    finally:
        bridge.close()
        listener.close()
    assert got[0].battery_v == pytest.approx(24.6, rel=1e-6)
    assert got[0].balancing and got[0].balance_mode == "balancing"
    assert got[0].timestamp.ToMicroseconds() == 5_000_000
    assert got[0].odometry_valid
    assert got[0].measured_speed_mps == pytest.approx(-0.125)
    assert got[0].measured_yaw_rate_rps == pytest.approx(math.radians(30.0))


def test_raw_lcm_bytes_are_recorded_to_mcap(bus, lcm_url, refs, tmp_path):
    from mcap.reader import make_reader

    path = tmp_path / "link.mcap"
    writer = McapRecordingWriter(path)
    bridge = LcmBridge(bus, lcm_url=lcm_url, record=writer)
    refs.wait_for(lambda r: r.seq >= 3)
    bridge.close()
    writer.finish()
    with open(path, "rb") as f:
        reader = make_reader(f)
        records = [(schema, channel, message) for schema, channel, message in reader.iter_messages()]
    assert records
    schema, channel, message = records[0]
    assert channel.topic == f"lcm/{CH.motion_ref}" and channel.message_encoding == "lcm"
    assert b"struct motion_ref_t" in schema.data
    assert motion_ref_t.decode(message.data).seq >= 1


def test_killing_the_executive_zeroes_references_within_0_35_s(bus, endpoint, lcm_url, refs):
    slam = live_slam(bus)
    arbiter = ArbiterNode(bus)
    bridge = LcmBridge(bus, lcm_url=lcm_url)
    child = subprocess.Popen([sys.executable, str(STUB), endpoint, "0.2", "0.1"],
                             env=python_env(), stdout=subprocess.PIPE, text=True)
    try:
        assert wait_for_node(bus, "executive", 20.0), "the executive stand-in never came up"
        t_moving, moving = refs.wait_for(lambda r: not r.bridge_zero and r.velocity_ref > 0, timeout_s=20.0)
        assert moving.velocity_ref == pytest.approx(0.2 * 32.0)
        t_kill = time.monotonic()
        child.kill()
        t_zero, zero = refs.wait_for(lambda r: r.velocity_ref == 0.0 and r.yaw_rate_ref == 0.0, after=t_kill)
        assert t_zero - t_kill <= 0.35, f"zero after {t_zero - t_kill:.3f} s"
        assert zero.bridge_zero
        assert "executive" in bridge.core.gone
    finally:
        child.kill()
        child.wait(timeout=5)
        bridge.close()
        arbiter.close()
        slam.close()


def _pad(buttons: dict[int, bool], deadman: bool = False) -> joystick_t:
    js = joystick_t()
    js.deadman = deadman
    js.num_buttons = 8
    js.buttons = [bool(buttons.get(i, False)) for i in range(8)]
    return js


def test_the_local_pad_engages_the_estop_and_releases_it_only_with_the_deadman_held(bus_pair, lcm_url, refs):
    """The pad is the local release path: its button press reaches the arbiter as cmd/estop/clear."""
    bus_a, bus_b = bus_pair
    arbiter = ArbiterNode(bus_b)
    bridge = LcmBridge(bus_b, lcm_url=lcm_url, watch=("arbiter",))
    pad = lcm.LCM(lcm_url)
    sc = JoystickScale()
    try:
        assert wait_for_match(bridge.publisher("cmd/estop")) and wait_for_match(bridge.publisher("cmd/estop/clear"))

        def press(buttons: dict[int, bool], deadman: bool, topic: str, count: int) -> None:
            pad.publish(CH.joystick, _pad(buttons, deadman).encode())
            pad.publish(CH.joystick, _pad({}, deadman).encode())  # released again
            assert arbiter.wait_received(topic, count, 5.0), f"{topic} never reached the arbiter"

        press({sc.estop_button: True}, False, "cmd/estop", 1)
        assert arbiter.core.estop_engaged
        # START without the dead-man: nothing is sent (the next press with it is message 1 on clear).
        pad.publish(CH.joystick, _pad({sc.clear_button: True}, False).encode())
        pad.publish(CH.joystick, _pad({}, False).encode())
        press({sc.clear_button: True}, True, "cmd/estop/clear", 1)
        assert not arbiter.core.estop_engaged
        # One message each: the LCM messages are handled in order, so the first press's publication
        # arrived long before the release was applied.
        assert arbiter.stats()["cmd/estop/clear"]["received"] == 1
        assert arbiter.stats()["cmd/estop"]["received"] == 1  # a press is one message, not one per frame
    finally:
        bridge.close()
        arbiter.close()
