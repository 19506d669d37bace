"""The Foxglove channels derived from bus messages (common/foxglove_channels.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from scipy.spatial.transform import Rotation

from bus_schemas import sk8o_msgs_pb2 as m
from common.foxglove_channels import COLOUR_TOPIC, DEPTH_TOPIC, TF_TOPIC, FoxgloveChannels


def slam_pose(x: float, y: float, yaw: float, cam_xyz, cam_rot: Rotation) -> m.SlamPose:
    p = m.SlamPose(frame_id="map")
    p.timestamp.FromNanoseconds(1_000)
    p.robot.x_m, p.robot.y_m, p.robot.yaw_rad = x, y, yaw
    t = p.t_map_camera
    t.translation.x, t.translation.y, t.translation.z = cam_xyz
    t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w = cam_rot.as_quat()
    return p


def test_the_camera_transform_is_relative_to_base_link_so_the_chain_gives_back_the_map_pose():
    yaw = math.radians(30.0)
    base = Rotation.from_euler("z", yaw)
    mount = Rotation.from_euler("ZYX", [-90.0, 0.0, -100.0], degrees=True)  # optical frame, pitched
    offset = np.array([0.12, 0.0, 0.45])
    cam_rot = base * mount
    cam_xyz = np.array([2.0, 1.0, 0.0]) + base.apply(offset)
    derived = FoxgloveChannels().derive("slam/pose", slam_pose(2.0, 1.0, yaw, cam_xyz, cam_rot))
    tf = FrameTransforms.FromString(next(d.data for d in derived if d.topic == TF_TOPIC))
    by_child = {t.child_frame_id: t for t in tf.transforms}
    assert by_child["base_link"].parent_frame_id == "map"
    cam = by_child["camera"]
    assert cam.parent_frame_id == "base_link"
    got_xyz = np.array([cam.translation.x, cam.translation.y, cam.translation.z])
    got_rot = Rotation.from_quat([cam.rotation.x, cam.rotation.y, cam.rotation.z, cam.rotation.w])
    assert np.allclose(got_xyz, offset, atol=1e-9)
    assert (got_rot.inv() * mount).magnitude() < 1e-9


def frame(stamp_s: float, w: int = 8, h: int = 6) -> m.RgbdFrame:
    f = m.RgbdFrame(colour_rgb8=bytes(w * h * 3), depth_u16=bytes(w * h * 2), depth_scale_m=0.001)
    f.intrinsics.width, f.intrinsics.height, f.intrinsics.fx, f.intrinsics.fy = w, h, 5.0, 5.0
    f.timestamp.FromNanoseconds(int(stamp_s * 1e9))
    return f


def test_camera_images_are_rate_limited_by_frame_stamp_colour_and_depth_each_at_its_own_rate():
    fc = FoxgloveChannels(camera_period_s=0.2, depth_period_s=1.0)
    topics = [sorted(d.topic for d in fc.derive("camera/rgbd", frame(i / 15.0))) for i in range(31)]
    colour_frames = [i for i, t in enumerate(topics) if COLOUR_TOPIC in t]
    depth_frames = [i for i, t in enumerate(topics) if DEPTH_TOPIC in t]
    assert colour_frames == [0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30]
    assert depth_frames == [0, 15, 30]
    fc.reset()
    assert fc.camera_due(0), "a seek back starts the previews again"


@pytest.mark.parametrize("topic", ["slam/pose", "executive/tree", "camera/rgbd"])
def test_a_message_that_does_not_parse_or_convert_is_counted_never_raised(topic):
    fc = FoxgloveChannels()
    assert fc.derive_bytes(topic, b"\xff\xff\xff\xff") == []
    assert fc.errors == 1


def test_a_frame_whose_size_does_not_match_its_bytes_is_counted():
    fc = FoxgloveChannels()
    bad = frame(0.0)
    bad.intrinsics.width = 9
    assert fc.derive("camera/rgbd", bad) == [] and fc.errors == 1
