import dataclasses
import math

import numpy as np
import pytest

from common.geometry import ypr_from_rotation
from sim.collision import footprint_collides, min_clearance_m, nearest_obstacle
from sim.dynamics import Sk8oDynamics
from sim.robot import RobotParams, RobotParamsError
from sim.world import load_world

DT = 1.0 / 15.0


def quiet_params(**kw):
    return dataclasses.replace(RobotParams(), roll_noise_deg=0.0, slip_noise_fraction=0.0,
                               yaw_rate_noise_rps=0.0, **kw)


def drive(dyn, speed, yaw_rate, seconds):
    return [dyn.step(speed, yaw_rate, DT) for _ in range(int(round(seconds / DT)))]


def test_pitch_follows_acceleration_with_overshoot_and_returns_upright():
    dyn = Sk8oDynamics(quiet_params(), (0.0, 0.0, 0.0), seed=0)
    states = drive(dyn, 0.25, 0.0, 4.0)
    pitch = np.array([s.pitch_rad for s in states])
    peak = int(np.argmax(pitch))
    assert pitch[peak] > math.radians(1.5), "the body leans forward to accelerate"
    assert states[peak].accel_mps2 > 0.1
    assert pitch[peak:].min() < -0.05 * pitch[peak], "damped overshoot past upright"
    assert abs(pitch[-1]) < math.radians(0.1), "upright again at constant speed"
    assert max(abs(s.pitch_rate_rps) for s in states) > math.radians(5.0), "pitch-rate spike"
    assert states[-1].speed_mps == pytest.approx(0.25, rel=0.02)


def test_braking_pitches_backwards():
    dyn = Sk8oDynamics(quiet_params(), (0.0, 0.0, 0.0), seed=0)
    drive(dyn, 0.25, 0.0, 4.0)
    states = drive(dyn, 0.0, 0.0, 1.0)
    assert min(s.pitch_rad for s in states) < -math.radians(1.5)


def test_speed_and_yaw_rate_lag_behind_their_references():
    dyn = Sk8oDynamics(quiet_params(), (0.0, 0.0, 0.0), seed=0)
    first = dyn.step(0.25, 0.5, DT)
    assert 0.0 < first.speed_mps < 0.25 * 0.5
    assert 0.0 < first.yaw_rate_rps < 0.5
    later = drive(dyn, 0.25, 0.5, 2.0)[-1]
    assert later.speed_mps == pytest.approx(0.25, rel=0.02)
    assert later.yaw_rate_rps == pytest.approx(0.5, rel=0.02)


def test_same_seed_gives_same_trajectory_and_noise_changes_with_seed():
    def run(seed):
        dyn = Sk8oDynamics(RobotParams(), (1.0, 2.0, 0.3), seed=seed)
        return [(s.x, s.y, s.yaw, s.roll_rad) for s in drive(dyn, 0.25, 0.2, 3.0)]

    assert run(4) == run(4)
    assert run(4) != run(5)


def test_camera_is_045_m_high_and_pitched_down_at_rest():
    dyn = Sk8oDynamics(RobotParams(), (1.0, 2.0, math.radians(30.0)), seed=0)
    T = dyn.T_world_camera()
    assert T[2, 3] == pytest.approx(0.45)
    optical_axis = T[:3, 2]
    assert math.degrees(math.asin(-optical_axis[2])) == pytest.approx(10.0)
    assert math.degrees(math.atan2(optical_axis[1], optical_axis[0])) == pytest.approx(30.0)


def test_camera_pitches_down_when_body_leans_forward():
    dyn = Sk8oDynamics(quiet_params(), (0.0, 0.0, 0.0), seed=0)
    rest_down = -dyn.T_world_camera()[2, 2]
    states = drive(dyn, 0.25, 0.0, 0.3)
    assert states[-1].pitch_rad > 0
    assert -dyn.T_world_camera()[2, 2] > rest_down
    _, body_pitch, _ = ypr_from_rotation(dyn.T_world_body()[:3, :3])
    assert body_pitch == pytest.approx(states[-1].pitch_rad)


def test_robot_params_yaml_errors_name_line_and_key(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text("width_m: 0.32\nspeed_tua_s: 0.3\n")
    with pytest.raises(RobotParamsError, match=rf"{path}:2:1: speed_tua_s: .*did you mean 'speed_tau_s'"):
        RobotParams.load(path)
    assert RobotParams.load() == RobotParams()


def test_collision_with_a_box_is_detected():
    world = load_world("lab")  # island desk: centre (4.4, 3.0), 1.4 x 0.9 m
    assert footprint_collides(world, 4.4, 3.0)
    assert footprint_collides(world, 4.4 - 0.7 - 0.1, 3.0), "footprint overlaps the desk edge"
    assert not footprint_collides(world, 4.4 - 0.7 - 0.2, 3.0)
    assert min_clearance_m(world, 4.4 - 0.7 - 0.5, 3.0) == pytest.approx(0.5)


def test_nearest_obstacle_names_the_wall_box_or_cylinder_and_agrees_with_min_clearance():
    world = load_world("lab")
    desk = nearest_obstacle(world, 4.4 - 0.7 - 0.5, 3.0)
    assert (desk.kind, desk.name, desk.label) == ("box", "island", "box 'island'")
    assert desk.clearance_m == pytest.approx(0.5)
    inside = nearest_obstacle(world, 4.4, 3.0)
    assert inside.name == "island" and inside.clearance_m < 0, "inside the footprint is negative"
    stool = nearest_obstacle(world, 3.2 + 0.17 + 0.05, 1.3)
    assert stool.label == "cylinder 'stool_1'" and stool.clearance_m == pytest.approx(0.05)
    wall = nearest_obstacle(world, 1.0, 0.1)
    assert wall.label == "wall 'south'" and wall.clearance_m == pytest.approx(0.1)
    for x, y in [(1.0, 3.0), (3.0, 2.0), (6.0, 4.0)]:
        assert min_clearance_m(world, x, y) == nearest_obstacle(world, x, y).clearance_m


def test_thin_leg_collides_but_table_top_above_the_robot_does_not():
    world = load_world("cluttered")
    leg = next(c for c in world.cylinders if c.name == "table_a_leg0")
    assert footprint_collides(world, leg.centre_xy[0] + 0.15, leg.centre_xy[1])
    top = next(b for b in world.boxes if b.name == "table_a_top")
    assert min_clearance_m(world, *top.centre_xy) > 0.16, "under the 0.72 m table top, between legs"
