"""The perception node: the bus adapter of :class:`perception.core.PerceptionCore`.

- reads ``camera/rgbd`` and the pose (``sim/truth`` now, ``slam/pose`` once SLAM runs) through
  rings of one, and integrates every ``integrate_every``-th new frame on a worker timer;
- publishes ``map/grid`` (foxglove.Grid, log-odds) every ``publish_period_s`` of the node's clock,
  ``perception/floor`` when the floor estimate changes, ``perception/status`` with each grid;
- hands every ``perception/control`` request to ``PerceptionCore.apply_control``.

``PerceptionConfig`` and ``PerceptionCore`` live in ``perception/core.py`` and are re-exported here
for callers that build the node.
"""

from __future__ import annotations

import threading

import numpy as np

from common.geometry import transform_from_msg
from perception.core import PerceptionConfig, PerceptionCore
from perception.sources import frame_from_msg

T_from_msg = transform_from_msg  # 4x4 transform of a bus Transform message


def pose_from_msg(topic_name: str, msg) -> np.ndarray:
    """T_map_camera of a ``sim/truth`` or ``slam/pose`` message."""
    return T_from_msg(msg.t_map_camera)


class PerceptionNode:
    """Bus adapter of :class:`PerceptionCore` (see the module docstring for topics)."""

    def __init__(self, node, config: PerceptionConfig | None = None) -> None:
        self.node = node
        self.core = PerceptionCore(config)
        self._lock = threading.Lock()
        # Latest frame and pose, stored by quick callbacks (a slot of one: never a queue).
        self._frame = None
        self._pose = None
        self._map_id = ""  # the SLAM map frame the grid is in
        self.frame_arrived = threading.Event()
        self.pose_arrived = threading.Event()
        self.control_applied = threading.Event()
        self._last_seq = -1
        self._last_sender = ""
        node.subscribe("camera/rgbd", self._on_frame)
        node.subscribe(self.core.config.pose_topic, self._on_pose)
        node.subscribe("perception/control", self._on_control)
        node.every(self.core.config.poll_period_s, self.poll, name="integrate")
        node.every(self.core.config.publish_period_s, self.publish_grid, name="publish_grid")

    def _on_frame(self, received) -> None:
        self._frame = received
        self.frame_arrived.set()

    def _on_pose(self, received) -> None:
        map_id = getattr(received.msg, "map_id", "")
        if map_id and self._map_id and map_id != self._map_id:
            # SLAM restarted: its poses are in a new frame, the grid so far in the old one.
            with self._lock:
                self.core.reset_map()
            self.node.log_warning(f"SLAM map frame changed ({self._map_id} -> {map_id}): the grid was reset")
        if map_id:
            self._map_id = map_id
        self._pose = received
        self.pose_arrived.set()

    def _on_control(self, received) -> None:
        with self._lock:
            self.core.apply_control(received.msg)
        self.control_applied.set()

    def poll(self) -> bool:
        """Integrate the newest frame if it is new; True when a frame was handled."""
        received = self._frame
        if received is None or received.seq == self._last_seq:
            return False
        if 0 < self._last_seq < received.seq and received.sender == self._last_sender:
            self.node.count_skipped("camera/rgbd", received.seq - self._last_seq - 1)
        self._last_seq, self._last_sender = received.seq, received.sender
        self.frame_arrived.clear()
        pose = self._pose
        T = pose_from_msg(pose.topic, pose.msg) if pose is not None else None
        frame = frame_from_msg(received.msg)
        with self._lock:
            self.core.on_frame(frame, T, pose.msg.timestamp.ToNanoseconds() if pose is not None else None)
            if self.core.floor_changed:
                self.core.floor_changed = False
                self.node.publish("perception/floor", self.core.floor_message(self.node.clock.now_ns()))
        return True

    def publish_grid(self) -> None:
        """Publish map/grid and perception/status now (the timer calls this every period)."""
        now = self.node.clock.now_ns()
        with self._lock:
            grid = self.core.grid_message(now)
            status = self.core.status_message(now)
            # Again with every grid: a SLAM that (re)starts after the floor was found aligns with it.
            floor = self.core.floor_message(now) if self.core.floor is not None else None
        self.node.publish("map/grid", grid, now)
        self.node.publish("perception/status", status, now)
        if floor is not None:
            self.node.publish("perception/floor", floor, now)

    def stats(self) -> dict:
        with self._lock:
            return {"bus": self.node.stats(), **self.core.stats()}


def run_perception_node(bus_config=None, config: PerceptionConfig | None = None, clock=None) -> None:
    """Entry point for ``sk8o node perception``: run until SIGINT/SIGTERM."""
    from bus.node import Bus, Node

    bus = Bus(bus_config)
    node = Node("perception", bus, clock)
    PerceptionNode(node, config)
    try:
        node.spin()
    finally:
        bus.close()


__all__ = ["PerceptionConfig", "PerceptionCore", "PerceptionNode", "pose_from_msg", "run_perception_node"]
