"""`sk8o node slam` over a real Zenoh session: frames in, floor-aligned poses and tracking out."""

from __future__ import annotations

import threading

import numpy as np

from bus import Node
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import D455_640x480, frame_to_msg
from common.geometry import invert_transform, quaternion_from_rotation
from perception.floor import estimate_floor
from perception.slam_node import SlamNode
from sim.dynamics import Sk8oDynamics
from sim.render import Renderer
from sim.robot import RobotParams
from sim.world import load_world


def test_slam_node_publishes_tracking_and_floor_aligned_poses(bus_pair):
    a, b = bus_pair
    slam = SlamNode(a)
    feeder = Node("camera", b)
    poses: list = []
    states: list = []
    got = threading.Condition()

    def on_pose(r) -> None:
        with got:
            poses.append(r.msg)
            got.notify_all()

    def on_tracking(r) -> None:
        with got:
            states.append(r.msg.state)
            got.notify_all()

    feeder.subscribe("slam/pose", on_pose)
    feeder.subscribe("slam/tracking", on_tracking)
    frames, floor_pub = feeder.publisher("camera/rgbd"), feeder.publisher("perception/floor")
    assert wait_for_match(frames) and wait_for_match(floor_pub)
    assert wait_for_match(slam.publisher("slam/pose")) and wait_for_match(slam.publisher("slam/tracking"))

    world = load_world("lab")
    intr = D455_640x480.scaled(320, 240)
    renderer = Renderer(world, intr, seed=1)
    dyn = Sk8oDynamics(RobotParams(), world.start_pose, seed=1)
    T_map_world = invert_transform(world.T_world_map())
    first = renderer.render(dyn.T_world_camera(), stamp_ns=0)
    floor = estimate_floor(first.depth_mm, intr)
    msg = m.FloorPlane(valid=True, camera_height_m=floor.camera_height_m, method=floor.method)
    q = quaternion_from_rotation(floor.R_floor_camera)
    msg.r_floor_camera.x, msg.r_floor_camera.y, msg.r_floor_camera.z, msg.r_floor_camera.w = q
    truth = {}
    for i in range(30):
        stamp = int(i * 1e9 / 15)
        frame = first if i == 0 else renderer.render(dyn.T_world_camera(), stamp_ns=stamp)
        truth[stamp] = T_map_world @ dyn.T_world_camera()
        frames.publish(frame_to_msg(frame, "sim"), stamp)
        if i == 0:
            floor_pub.publish(msg, stamp)
        with got:  # one frame at a time: the node tracks only the newest frame
            assert got.wait_for(lambda stamp=stamp, i=i: len(poses) + len(states) > 0 and (
                (poses and poses[-1].timestamp.ToNanoseconds() == stamp) or
                (i == 0 and states)), 20)
        dyn.step(0.2, 0.0, 1 / 15)
    slam.close()
    feeder.close()
    assert m.TrackingStatus.OK in states
    last = poses[-1]
    T_true = truth[last.timestamp.ToNanoseconds()]
    assert abs(last.robot.x_m - T_true[0, 3]) < 0.03 and abs(last.robot.y_m - T_true[1, 3]) < 0.03
    assert abs(last.t_map_camera.translation.z - T_true[2, 3]) < 0.02, "height comes from the floor"
    assert last.robot.x_m > 0.1, "the robot moved forward in the map frame"
    assert np.isfinite(last.yaw_rate_rps)
