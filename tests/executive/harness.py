"""Drive a real ExecutiveNode over a real Zenoh session with scripted inputs, tick by tick."""

from __future__ import annotations

import math
import threading

import numpy as np

from bus import Node, SimClock
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from common.geometry import quaternion_from_rotation, rotation_from_ypr
from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry, grid_to_msg
from executive.mission import load_mission_text
from executive.node import ExecutiveNode

PERIOD_S = 1.0 / 15.0

TEST_MISSION = """
mission: {name: harness, description: drive to a goal under both guards}
parameters:
  goal: {type: point2, default: {x: 3.0, y: 0.0}}
tree:
  sequence:
    children:
      - set_goal: {goal: $goal}
      - plan: {}
      - guard:
          name: tracking guard
          condition: {stop_on_tracking_loss: {stale_after_s: 0.3, relocalise_timeout_s: 2.0}}
          child:
            parallel:
              policy: success_on_one
              children:
                - guard:
                    name: rate guard
                    condition: {pause_on_excessive_rate: {max_yaw_rate_dps: 45.0, max_pitch_rate_dps: 30.0,
                                                          resume_after_s: 0.2}}
                    child: {replan: {period_s: 1.5}}
                - sequence:
                    children:
                      - follow_carrot: {tolerance_m: 0.15}
                      - goal_reached: {tolerance_m: 0.15}
"""


def open_room(size_m: float = 8.0) -> tuple[np.ndarray, GridGeometry]:
    """Known-free square room with walls, centred on the map origin."""
    geometry = GridGeometry.centred(size_m, size_m, 0.1)
    grid = np.full(geometry.shape, LOGODDS_MIN, dtype=np.float32)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = LOGODDS_MAX
    return grid, geometry


class Collected:
    def __init__(self) -> None:
        self.items: list = []
        self.cond = threading.Condition()

    def add(self, r) -> None:
        with self.cond:
            self.items.append(r)
            self.cond.notify_all()

    def wait(self, pred, timeout_s: float = 10.0) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: pred(self.items), timeout_s)


class ExecutiveHarness:
    def __init__(self, bus_pair, mission_text: str = TEST_MISSION, overrides=()) -> None:
        a, b = bus_pair
        self.clock = SimClock(1_000_000_000)
        self.exe = ExecutiveNode(load_mission_text(mission_text, "harness.yaml", overrides), bus=a,
                                 clock=self.clock)
        self.world = Node("world", b, clock=self.clock)
        self.perception = Node("perception", b, clock=self.clock)  # the one sender grids are taken from
        self.watch = Node("observer", b, clock=self.clock)
        self.seen = {t: Collected() for t in ("cmd/auto", "executive/tree", "perception/control",
                                               "plan/path", "executive/status")}
        for t, c in self.seen.items():
            self.watch.subscribe(t, c.add)
        self.pubs = {t: self.world.publisher(t) for t in ("slam/pose", "slam/tracking", "executive/command")}
        self.pubs["map/grid"] = self.perception.publisher("map/grid")
        for p in self.pubs.values():
            assert wait_for_match(p), f"executive never subscribed to {p.topic.name}"
        for t in self.seen:
            assert wait_for_match(self.exe.publisher(t)), f"observer never subscribed to {t}"
        self.x, self.y, self.yaw = 0.0, 0.0, 0.0
        self.yaw_rate_rps = 0.0
        self.pitch_rate_rps = 0.0
        self.tracking = m.TrackingStatus.OK
        self.pose_fresh = True

    def send(self, topic: str, msg) -> None:
        seq = self.pubs[topic].publish(msg)
        assert self.exe.inputs.wait_for(topic, seq), f"{topic} seq {seq} never reached the executive"

    def send_grid(self, grid: np.ndarray, geometry: GridGeometry) -> None:
        self.send("map/grid", grid_to_msg(grid, geometry, self.clock.now_ns()))

    def command(self, action: int, x: float = 0.0, y: float = 0.0) -> None:
        msg = m.OperatorCommand(action=action, sender="test")
        msg.goal.x, msg.goal.y = x, y
        self.send("executive/command", msg)

    def _send_pose(self) -> None:
        now = self.clock.now_ns()
        pose = m.SlamPose(frame_id="map", yaw_rad=self.yaw, yaw_rate_rps=self.yaw_rate_rps,
                          pitch_rate_rps=self.pitch_rate_rps, source="test")
        pose.timestamp.FromNanoseconds(now)
        pose.robot.x_m, pose.robot.y_m, pose.robot.yaw_rad = self.x, self.y, self.yaw
        q = quaternion_from_rotation(rotation_from_ypr(self.yaw, 0.0, 0.0))
        pose.t_map_camera.rotation.x, pose.t_map_camera.rotation.y, pose.t_map_camera.rotation.z, \
            pose.t_map_camera.rotation.w = q
        pose.t_map_camera.translation.x, pose.t_map_camera.translation.y = self.x, self.y
        self.send("slam/pose", pose)
        tr = m.TrackingStatus(state=self.tracking, backend="test")
        tr.timestamp.FromNanoseconds(now)
        self.send("slam/tracking", tr)

    def tick(self) -> tuple[m.VelocityCommand, m.TreeSnapshot]:
        """Advance one control period, send the scripted inputs, tick once; what the bus saw."""
        self.clock.advance_s(PERIOD_S)
        if self.pose_fresh:
            self._send_pose()
        result = self.exe.tick_once()
        tick = result.tick
        trees = self.seen["executive/tree"]
        assert trees.wait(lambda items: any(r.msg.tick == tick for r in items))
        cmds = self.seen["cmd/auto"]
        stamp = result.command.timestamp.ToNanoseconds()
        assert cmds.wait(lambda items: any(r.msg.timestamp.ToNanoseconds() == stamp for r in items))
        cmd = [r.msg for r in cmds.items if r.msg.timestamp.ToNanoseconds() == stamp][-1]
        tree = [r.msg for r in trees.items if r.msg.tick == tick][-1]
        # the scripted robot obeys the command it was given (unicycle)
        self.yaw += cmd.yaw_rate_rps * PERIOD_S
        self.x += cmd.speed_mps * math.cos(self.yaw) * PERIOD_S
        self.y += cmd.speed_mps * math.sin(self.yaw) * PERIOD_S
        return cmd, tree

    def close(self) -> None:
        self.exe.close()
        self.world.close()
        self.perception.close()
        self.watch.close()


def node_status(tree: m.TreeSnapshot, name: str) -> str:
    return next(n.status for n in tree.nodes if n.name == name)
