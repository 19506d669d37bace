"""The pure arbiter: precedence, limits, watchdog, e-stop latch, non-finite inputs."""

import math

import pytest

from robot.arbiter import Arbiter as GatedArbiter
from robot.arbiter import ArbiterError, ArbiterLimits, Mode, VelocityRef

MS = 1_000_000
LIMITS = ArbiterLimits()


def Arbiter(**settings) -> GatedArbiter:  # noqa: N802 - reads like the class in the tests below
    """An arbiter without the pose gate: these tests are about precedence (the gate has its own)."""
    return GatedArbiter(pose_timeout_s=None, **settings)


def test_fresh_auto_command_passes_through():
    arb = Arbiter()
    arb.on_auto(VelocityRef(0.1, 0.2), 0)
    out = arb.output(50 * MS)
    assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (0.1, 0.2, Mode.AUTO)
    assert not out.limited


def test_limits_clip_speed_and_yaw_rate_both_ways():
    arb = Arbiter()
    arb.on_auto(VelocityRef(1.0, -3.0), 0)
    out = arb.output(0)
    assert out.speed_mps == LIMITS.max_speed_mps
    assert out.yaw_rate_rps == -LIMITS.max_yaw_rate_rps
    assert out.limited and "clipped" in out.reason
    arb.on_auto(VelocityRef(-1.0, 3.0), 0)
    out = arb.output(0)
    assert (out.speed_mps, out.yaw_rate_rps) == (-LIMITS.max_speed_mps, LIMITS.max_yaw_rate_rps)


def test_watchdog_zeroes_once_auto_is_older_than_limit():
    arb = Arbiter(watchdog_s=0.3)
    arb.on_auto(VelocityRef(0.2, 0.1), 0)
    assert arb.output(300 * MS).mode == Mode.AUTO
    out = arb.output(301 * MS)
    assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (0.0, 0.0, Mode.WATCHDOG)
    assert "no auto command" in out.reason
    arb.on_auto(VelocityRef(0.2, 0.1), 400 * MS)
    assert arb.output(410 * MS).mode == Mode.AUTO


def test_no_command_at_all_is_zero():
    out = Arbiter().output(10 * MS)
    assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (0.0, 0.0, Mode.ZERO)


def test_manual_overrides_auto_and_holds_after_last_message():
    arb = Arbiter(manual_hold_s=0.5)
    arb.on_auto(VelocityRef(0.2, 0.0), 0)
    arb.on_manual(VelocityRef(-0.1, 0.3, active=True), 10 * MS)
    for t in (20, 200, 300):
        arb.on_auto(VelocityRef(0.2, 0.0), t * MS)
        out = arb.output(t * MS)
        assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (-0.1, 0.3, Mode.MANUAL)
    arb.on_auto(VelocityRef(0.2, 0.0), 520 * MS)
    assert arb.output(520 * MS).mode == Mode.AUTO


def test_released_joystick_holds_zero_before_handing_back():
    arb = Arbiter(manual_hold_s=0.5)
    arb.on_manual(VelocityRef(0.2, 0.0, active=True), 0)
    arb.on_manual(VelocityRef(0.2, 0.0, active=False), 100 * MS)
    arb.on_auto(VelocityRef(0.1, 0.0), 200 * MS)
    out = arb.output(200 * MS)
    assert (out.speed_mps, out.mode) == (0.0, Mode.MANUAL)
    arb.on_auto(VelocityRef(0.1, 0.0), 600 * MS)
    assert arb.output(600 * MS).mode == Mode.AUTO


def test_manual_command_is_clipped_too():
    arb = Arbiter()
    arb.on_manual(VelocityRef(5.0, 0.0), 0)
    out = arb.output(0)
    assert out.speed_mps == LIMITS.max_speed_mps and out.mode == Mode.MANUAL and out.limited


def test_estop_latches_over_manual_and_auto_until_cleared():
    arb = Arbiter()
    arb.on_estop(True, "bumper")
    arb.on_auto(VelocityRef(0.2, 0.0), 0)
    arb.on_manual(VelocityRef(0.2, 0.0), 0)
    out = arb.output(0)
    assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (0.0, 0.0, Mode.ESTOP)
    assert out.reason == "bumper"
    assert arb.output(10_000 * MS).mode == Mode.ESTOP  # time alone never clears it
    arb.on_estop(False)
    arb.on_auto(VelocityRef(0.2, 0.0), 10_000 * MS)
    assert arb.output(10_000 * MS).mode == Mode.AUTO


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_commands_become_zero(bad):
    arb = Arbiter()
    arb.on_auto(VelocityRef(bad, 0.1), 0)
    out = arb.output(0)
    assert (out.speed_mps, out.yaw_rate_rps) == (0.0, 0.0)
    arb.on_manual(VelocityRef(0.1, bad), 0)
    out = arb.output(0)
    assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (0.0, 0.0, Mode.MANUAL)
    assert arb.rejected == 2


def test_invalid_settings_are_rejected():
    with pytest.raises(ArbiterError):
        ArbiterLimits(max_speed_mps=-1.0)
    with pytest.raises(ArbiterError):
        Arbiter(watchdog_s=0.0)


def test_autonomy_needs_a_live_pose_source_and_zeroes_within_its_timeout():
    arb = GatedArbiter(pose_timeout_s=0.3)
    arb.on_auto(VelocityRef(0.2, 0.1), 0)
    out = arb.output(0)
    assert (out.speed_mps, out.mode, out.reason) == (0.0, Mode.ZERO, "no pose from SLAM yet")
    arb.on_pose(0, stamp_ns=0)
    assert arb.output(10 * MS).mode == Mode.AUTO
    for t in range(50, 400, 50):  # autonomy keeps commanding; SLAM stays silent
        arb.on_auto(VelocityRef(0.2, 0.1), t * MS)
    assert arb.output(300 * MS).mode == Mode.AUTO
    out = arb.output(301 * MS)
    assert (out.speed_mps, out.yaw_rate_rps, out.mode) == (0.0, 0.0, Mode.WATCHDOG)
    assert "no pose from SLAM for 0.30 s" in out.reason
    arb.on_manual(VelocityRef(0.1, 0.0), 350 * MS)  # the joystick needs no SLAM
    assert arb.output(360 * MS).mode == Mode.MANUAL


def test_tracking_lost_clips_autonomy_to_the_blind_limits():
    from skills.safety_rules import RETRACE_MAX_SPEED_MPS, RETRACE_MAX_YAW_RATE_RPS

    arb = GatedArbiter()
    arb.on_tracking(0, good=False)
    arb.on_auto(VelocityRef(-0.2, -1.0), 0)
    out = arb.output(0)
    assert out.mode == Mode.AUTO and out.limited
    assert (out.speed_mps, out.yaw_rate_rps) == (-RETRACE_MAX_SPEED_MPS, -RETRACE_MAX_YAW_RATE_RPS)
    with pytest.raises(ArbiterError):
        GatedArbiter(pose_timeout_s=math.nan)


def test_a_slam_that_says_ok_but_sends_no_pose_gets_only_blind_limits():
    """A restarted SLAM not yet aligned reports OK every frame but publishes no pose (soak finding)."""
    from skills.safety_rules import RETRACE_MAX_SPEED_MPS

    arb = GatedArbiter(pose_timeout_s=0.3)
    arb.on_pose(0, stamp_ns=0)
    for t in range(50, 1000, 67):
        arb.on_tracking(t * MS, good=True)  # alive, "tracking ok", no pose
        arb.on_auto(VelocityRef(-0.2, 0.0), t * MS)
    out = arb.output(1000 * MS)
    assert out.mode == Mode.AUTO and "blind" in out.reason and out.speed_mps == -RETRACE_MAX_SPEED_MPS


def test_pose_age_counts_slam_latency_like_the_executive():
    arb = GatedArbiter(pose_timeout_s=0.3)
    arb.on_pose(400 * MS, stamp_ns=250 * MS)  # received 150 ms after its frame
    arb.on_auto(VelocityRef(0.2, 0.1), 540 * MS)
    assert arb.output(550 * MS).mode == Mode.AUTO and not arb.output(550 * MS).limited
    out = arb.output(560 * MS)  # 0.31 s after the frame, 0.16 s after receipt
    # Blind: never forward, and so no turn on the spot either (soak finding: 0.10 m/s forward).
    assert "blind" in out.reason and (out.speed_mps, out.yaw_rate_rps) == (0.0, 0.0)
    arb.on_pose(600 * MS, stamp_ns=30_000 * MS)  # a stamp from the future does not make it younger
    arb.on_tracking(800 * MS, good=True)
    arb.on_auto(VelocityRef(0.2, 0.0), 940 * MS)
    assert "blind" in arb.output(950 * MS).reason
