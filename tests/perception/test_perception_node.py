"""The perception node: pause/resume, floor initialisation, pose checks, and the bus adapter."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from synthetic_depth import T_world_camera_at, frame_of, render_depth

from common.camera import D455_640x480
from common.gridmap import OCCUPIED, classify, msg_to_grid
from perception.core import PerceptionConfig, PerceptionCore

INTR = D455_640x480.scaled(160, 120)
WALL = [(2.0, -3.0, 0.0, 2.2, 3.0, 2.0)]
T_CAM = T_world_camera_at(0.0, 0.0, 0.45, 0.0, math.radians(8.0))


def frames(count: int, boxes=WALL, T=T_CAM):
    depth = render_depth(INTR, T, boxes)
    return [frame_of(depth, INTR, stamp_ns=k * 66_666_667) for k in range(count)]


def test_paused_mapping_integrates_nothing_until_resumed() -> None:
    core = PerceptionCore()
    core.pause("turning too fast")
    assert [core.on_frame(f, T_CAM, f.stamp_ns) for f in frames(2)] == ["paused", "paused"]
    assert core.status_message(0).pause_reason == "turning too fast"
    assert not (classify(core.mapper.log_odds()) == OCCUPIED).any()
    core.resume()
    assert core.on_frame(frames(1)[0], T_CAM, 0) == "integrated"
    assert (classify(core.mapper.log_odds()) == OCCUPIED).any()
    assert core.status_message(0).mapping_enabled


def test_frame_without_a_matching_pose_is_not_mapped() -> None:
    core = PerceptionCore()
    frame = frames(1)[0]
    assert core.on_frame(frame, None) == "no_pose"
    assert core.on_frame(frame, T_CAM, frame.stamp_ns + 500_000_000) == "no_pose"
    assert core.counters.skipped_no_pose == 2


def test_integrate_every_third_frame() -> None:
    core = PerceptionCore(PerceptionConfig(integrate_every=3))
    outcomes = [core.on_frame(f, T_CAM, f.stamp_ns) for f in frames(6)]
    assert outcomes.count("integrated") == 2


def test_floor_is_published_after_ten_frames_and_reinitialised_on_request() -> None:
    core = PerceptionCore()
    for f in frames(9):
        core.on_frame(f, T_CAM, f.stamp_ns)
    assert not core.floor_message(0).valid
    core.on_frame(frames(1)[0], T_CAM, 0)
    msg = core.floor_message(0)
    assert msg.valid and msg.camera_height_m == pytest.approx(0.45, abs=0.01)
    assert math.degrees(msg.camera_pitch_rad) == pytest.approx(8.0, abs=0.5)
    core.request_floor_init()
    assert not core.floor_message(0).valid


def test_floor_failure_facing_a_wall_is_reported_with_its_reason() -> None:
    core = PerceptionCore()
    for f in frames(10, boxes=[(0.6, -3.0, 0.0, 0.8, 3.0, 2.0)]):
        core.on_frame(f, T_CAM, f.stamp_ns)
    msg = core.floor_message(0)
    assert not msg.valid and "wall" in msg.reason


def test_grid_message_decodes_to_the_mapped_grid() -> None:
    core = PerceptionCore()
    core.on_frame(frames(1)[0], T_CAM, 0)
    grid, geometry = msg_to_grid(core.grid_message(123))
    assert geometry == core.mapper.geometry
    np.testing.assert_array_equal(grid, core.mapper.log_odds())


def test_node_maps_frames_from_the_bus_and_obeys_pause(tmp_path) -> None:
    from bus.config import BusConfig
    from bus.node import Bus, Node
    from bus_schemas import sk8o_msgs_pb2 as m
    from common.clock import SimClock
    from common.geometry import quaternion_from_rotation
    from perception.node import PerceptionNode
    from perception.sources import frame_to_msg

    clock = SimClock()
    with Bus(BusConfig.isolated(listen=f"unixsock-stream/{tmp_path / 'bus.sock'}")) as bus:
        sender = Node("test_sim", bus, clock)
        node = Node("perception", bus, clock)
        perception = PerceptionNode(node, PerceptionConfig())
        got_grid = threading.Event()
        grids = []
        sender.subscribe("map/grid", lambda r: (grids.append(r.msg), got_grid.set()))

        def send(frame) -> None:
            truth = m.SimTruth()
            truth.timestamp.FromNanoseconds(frame.stamp_ns)
            t = truth.t_map_camera
            t.translation.x, t.translation.y, t.translation.z = T_CAM[:3, 3]
            t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w = quaternion_from_rotation(T_CAM[:3, :3])
            sender.publish("sim/truth", truth, frame.stamp_ns)
            sender.publish("camera/rgbd", frame_to_msg(frame), frame.stamp_ns)

        control = m.PerceptionControl(action=m.PerceptionControl.PAUSE_MAPPING, reason="test pause")
        sender.publish("perception/control", control)
        assert perception.control_applied.wait(5.0)
        assert not perception.core.mapping_enabled
        first = frames(1)[0]
        send(first)
        assert perception.frame_arrived.wait(5.0) and perception.pose_arrived.wait(5.0)
        assert perception.poll()
        assert perception.core.counters.skipped_paused == 1
        perception.core.resume()
        second = frames(2)[1]
        perception.pose_arrived.clear()
        send(second)
        assert perception.frame_arrived.wait(5.0) and perception.pose_arrived.wait(5.0)
        assert perception.poll()
        assert perception.core.counters.integrated == 1
        perception.publish_grid()
        assert got_grid.wait(5.0)
        grid, _ = msg_to_grid(grids[-1])
        assert (classify(grid) == OCCUPIED).any()
        node.close()
        sender.close()
