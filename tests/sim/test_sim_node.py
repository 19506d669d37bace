"""The simulator step function and its bus adapter (lockstep on a simulated clock, no sleeps)."""

import math
import queue

import numpy as np
import pytest

from bus import Bus, BusConfig, Node, free_tcp_endpoint
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import D455_640x480, frame_to_msg
from sim.node import SimCore, SimNode, robot_state_msg, truth_to_msg
from sim.world import load_world

SMALL = D455_640x480.scaled(80, 60)
DT = 1.0 / 15.0
TIMEOUT_S = 10.0


def test_without_command_the_robot_stays_at_the_map_origin():
    core = SimCore(load_world("lab"), intrinsics=SMALL, seed=1)
    for _ in range(15):
        frame, truth = core.step(None, DT)
    assert truth.robot_map[:2] == pytest.approx((0.0, 0.0), abs=1e-9)
    assert truth.T_map_camera[2, 3] == pytest.approx(0.45, abs=0.01)
    assert frame.stamp_ns == truth.stamp_ns == 15 * round(DT * 1e9)
    assert truth.contacts == 0 and not truth.in_collision


def test_driving_into_a_box_counts_one_contact_names_the_box_and_stops_the_robot():
    world = load_world("lab")  # island desk 2.7 m ahead of the start, front face at x = 3.7
    core = SimCore(world, intrinsics=SMALL, seed=1)
    for _ in range(15 * 16):
        _, truth = core.step((0.25, 0.0), DT, render=False)
    assert truth.contacts == 1, "pushing against the desk is one contact"
    assert truth.in_collision and truth.contact_obstacle == "box 'island'"
    assert m.SimTruth.FromString(truth_to_msg(truth).SerializeToString()).contact_obstacle == "box 'island'"
    assert truth.robot_world[0] < 3.7 - 0.16 + 0.02, "the desk stops the robot"
    assert truth.min_clearance_m < 0.02
    for _ in range(20):
        _, truth = core.step((-0.25, 0.0), DT, render=False)
    assert not truth.in_collision and truth.contact_obstacle == ""
    assert truth.contacts == 1


def test_wheels_measure_the_commanded_speed_in_free_space_and_zero_while_pushing_a_wall():
    core = SimCore(load_world("empty"), intrinsics=SMALL, seed=2)  # start (1, 3) facing the wall at x = 6
    free = []
    for _ in range(15 * 4):
        _, truth = core.step((0.25, 0.0), DT, render=False)
        free.append((truth.measured_speed_mps, truth.state.speed_mps))
    assert not truth.in_collision
    measured, wheel = np.array(free[-15:]).T
    assert measured == pytest.approx(0.25, abs=0.01), "the last second at full speed"
    assert measured == pytest.approx(wheel, rel=0.05), "small noise, not a different speed"
    assert core.measured_motion() == (truth.measured_speed_mps, truth.measured_yaw_rate_rps)
    pushing = []
    for _ in range(15 * 20):  # reaches the wall after ~16 s and keeps pushing
        _, truth = core.step((0.25, 0.0), DT, render=False)
        pushing.append(truth.measured_speed_mps)
    assert truth.in_collision and truth.contact_obstacle == "wall 'outer'"
    assert max(abs(v) for v in pushing[-15:]) < 0.01, "stalled wheels measure (almost) nothing"
    msg = robot_state_msg(truth)
    assert msg.odometry_valid and msg.balancing and msg.battery_v == pytest.approx(25.2)
    assert msg.measured_speed_mps == truth.measured_speed_mps
    assert msg.timestamp.ToNanoseconds() == truth.stamp_ns


def test_the_step_that_hits_an_obstacle_measures_stalled_wheels():
    core = SimCore(load_world("lab"), intrinsics=SMALL, seed=1)
    truth = None
    while truth is None or truth.contacts == 0:
        _, truth = core.step((0.25, 0.0), DT, render=False)
        assert truth.stamp_ns < 20e9, "the desk is 2.5 m ahead"
    assert truth.state.speed_mps == 0.0 and truth.measured_speed_mps == 0.0


def test_truth_map_pose_is_the_world_pose_seen_from_the_start():
    world = load_world("corridor")
    core = SimCore(world, intrinsics=SMALL, seed=0)
    for _ in range(30):
        _, truth = core.step((0.25, math.radians(10.0)), DT, render=False)
    x0, y0, yaw0 = world.start_pose
    xw, yw, yaww = truth.robot_world
    xm, ym, yawm = truth.robot_map
    assert xm == pytest.approx(math.cos(yaw0) * (xw - x0) + math.sin(yaw0) * (yw - y0), abs=1e-6)
    assert ym == pytest.approx(-math.sin(yaw0) * (xw - x0) + math.cos(yaw0) * (yw - y0), abs=1e-6)
    assert yawm == pytest.approx(yaww - yaw0, abs=1e-6)


def test_messages_carry_the_frame_and_truth():
    core = SimCore(load_world("empty"), intrinsics=SMALL, seed=0)
    frame, truth = core.step((0.2, 0.0), DT)
    fmsg = frame_to_msg(frame)
    assert len(fmsg.depth_u16) == 80 * 60 * 2 and fmsg.intrinsics.width == 80
    assert np.array_equal(np.frombuffer(fmsg.depth_u16, "<u2").reshape(60, 80), frame.depth_mm)
    tmsg = m.SimTruth.FromString(truth_to_msg(truth).SerializeToString())
    assert tmsg.step == 1 and tmsg.world == "empty"
    assert tmsg.t_map_camera.translation.z == pytest.approx(truth.T_map_camera[2, 3])
    assert tmsg.speed_mps == pytest.approx(truth.state.speed_mps)


@pytest.fixture
def buses():
    endpoint = free_tcp_endpoint()
    with Bus(BusConfig.isolated(listen=endpoint, robot="simtest")) as sim_bus, \
            Bus(BusConfig.isolated(connect=endpoint, robot="simtest")) as test_bus:
        yield sim_bus, test_bus


def test_lockstep_node_steps_once_per_motor_command_and_publishes_truth(buses):
    sim_bus, test_bus = buses
    sim = SimNode(load_world("empty"), sim_bus, mode="lockstep", intrinsics=SMALL, seed=0)
    driver = Node("driver", test_bus, sim.clock)
    truths: queue.Queue = queue.Queue()

    def on_frame(received):
        # The stand-in for perception + executive + arbiter: answer each frame with a command.
        cmd = m.MotorCommand(speed_mps=0.25, yaw_rate_rps=0.0, mode=m.MotorCommand.AUTO)
        driver.publish("cmd/motors", cmd, stamp_ns=received.stamp_ns)

    driver.subscribe("camera/rgbd", on_frame)
    driver.subscribe("sim/truth", lambda r: truths.put(r.msg))
    states: queue.Queue = queue.Queue()
    driver.subscribe("robot/state", lambda r: states.put(r.msg))
    try:
        for publisher in (sim.publisher("camera/rgbd"), sim.publisher("sim/truth"), sim.publisher("robot/state"),
                          driver.publisher("cmd/motors")):
            assert wait_for_match(publisher, TIMEOUT_S)
        last = sim.run_lockstep(45)
        assert sim.lockstep_timeouts == 0
        assert sim.core.steps == 45
        assert last.robot_map[0] == pytest.approx(0.25 * 3.0 - 0.25 * 0.35, abs=0.1)
        got = [truths.get(timeout=TIMEOUT_S) for _ in range(45)]
        assert [t.step for t in got] == list(range(1, 46))
        assert sim.clock.now_ns() == got[-1].timestamp.ToNanoseconds()
        reported = [states.get(timeout=TIMEOUT_S) for _ in range(45)]
        assert all(s.odometry_valid and s.balancing for s in reported)
        assert [s.timestamp.ToNanoseconds() for s in reported] == [t.timestamp.ToNanoseconds() for t in got]
        assert reported[-1].measured_speed_mps == pytest.approx(got[-1].speed_mps, rel=0.05)
    finally:
        driver.close()
        sim.close()


def test_stale_motor_command_is_treated_as_zero(buses):
    sim_bus, _ = buses
    sim = SimNode(load_world("empty"), sim_bus, mode="lockstep", intrinsics=SMALL, seed=0)
    try:
        sim._cmd = (0.25, 0.0, sim.clock.now_ns())
        assert sim.current_command() == (0.25, 0.0)
        sim.clock.advance_s(0.5)
        assert sim.current_command() == (0.0, 0.0)
        assert sim.stale_commands == 1
    finally:
        sim.close()


def test_realtime_mode_steps_on_the_node_clock_and_follows_motor_commands(buses):
    from common.clock import SimClock, nanoseconds

    sim_bus, test_bus = buses
    clock = SimClock(nanoseconds(10.0))
    sim = SimNode(load_world("empty"), sim_bus, clock=clock, mode="realtime", intrinsics=SMALL)
    driver = Node("driver", test_bus, clock)
    truths: queue.Queue = queue.Queue()
    driver.subscribe("sim/truth", lambda r: truths.put(r.msg))
    try:
        assert wait_for_match(sim.publisher("sim/truth"), TIMEOUT_S)
        assert wait_for_match(driver.publisher("cmd/motors"), TIMEOUT_S)
        driver.publish("cmd/motors", m.MotorCommand(speed_mps=0.25, mode=m.MotorCommand.AUTO))
        assert sim.wait_for_command(after_stamp_ns=clock.now_ns(), timeout_s=TIMEOUT_S)
        sim.start()
        clock.advance_s(DT)
        first = truths.get(timeout=TIMEOUT_S)
        assert first.step == 1 and first.speed_mps > 0.0
        speeds = []
        for _ in range(15):  # past the command timeout with no new command: the sim stops it
            clock.advance_s(DT)
            speeds.append(truths.get(timeout=TIMEOUT_S).speed_mps)
        assert speeds[-1] < speeds[0]
        assert sim.stale_commands > 0
    finally:
        driver.close()
        sim.close()



def test_realtime_frames_carry_the_clock_time_even_after_a_stall(buses):
    from common.clock import SimClock, nanoseconds

    sim_bus, _ = buses
    clock = SimClock(nanoseconds(5.0))
    sim = SimNode(load_world("empty"), sim_bus, clock=clock, mode="realtime", intrinsics=SMALL)
    try:
        clock.advance_s(0.7)  # the timer thread was late: several periods passed
        truth = sim.step_once()
        assert truth.stamp_ns == clock.now_ns()
        assert truth.state.time_s == pytest.approx(0.5), "one bounded step, not a jump"
    finally:
        sim.close()
