"""Collecting the executive's inputs into one snapshot per tick (see skills.inputs.InputSnapshot).

Zenoh-free: the executive node's subscriptions (`executive.node.BusInputs`), a lockstep simulation
or a rerun offer the messages.
"""

from __future__ import annotations

import threading
from typing import Callable

from common.gridmap import BadGridError, msg_to_grid
from common.received import Received
from skills.inputs import GridView, InputSnapshot

LATEST_TOPICS = ("slam/pose", "slam/tracking", "map/grid", "perception/floor", "perception/status",
                 "robot/state")
EVENT_TOPICS = ("executive/command",)
INPUT_TOPICS = LATEST_TOPICS + EVENT_TOPICS


class InputCollector:
    """Builds snapshots from messages offered to it, by whoever delivers them.

    Live, `BusInputs` offers messages from Zenoh subscribers; in lockstep simulation and in `sk8o rerun`
    the driver offers them directly in a fixed order, which makes runs repeatable.
    """

    def __init__(self) -> None:
        self._lock = threading.Condition()
        self._latest: dict[str, Received] = {}
        self._commands: list[Received] = []
        self._grid: GridView | None = None
        self._seen: dict[str, int] = {}
        self.bad_grids = 0
        self.last_bad_grid = ""
        self.on_refused: Callable[[str, str], None] | None = None  # (topic, why): the node's counters

    def offer(self, received: Received) -> None:
        with self._lock:
            if received.topic in EVENT_TOPICS:
                self._commands.append(received)
            else:
                self._latest[received.topic] = received
            self._seen[received.topic] = max(self._seen.get(received.topic, 0), received.seq)
            self._lock.notify_all()

    def wait_for(self, topic: str, seq: int, timeout_s: float = 10.0) -> bool:
        """Block until message ``seq`` of ``topic`` (or a later one) has been offered."""
        with self._lock:
            return self._lock.wait_for(lambda: self._seen.get(topic, 0) >= seq, timeout_s)

    def take(self, now_ns: int) -> InputSnapshot:
        with self._lock:
            latest = dict(self._latest)
            commands = tuple(self._commands)
            self._commands.clear()
        grid_msg = latest.get("map/grid")
        if grid_msg is not None and (self._grid is None or self._grid.seq != grid_msg.seq):
            try:
                log_odds, geometry = msg_to_grid(grid_msg.msg)
                self._grid = GridView(log_odds, geometry, grid_msg.seq, grid_msg.stamp_ns)
            except BadGridError as exc:
                self.bad_grids += 1
                self.last_bad_grid = str(exc)
                latest.pop("map/grid")
                if self.on_refused is not None:
                    self.on_refused("map/grid", str(exc))
        return InputSnapshot(now_ns=now_ns, latest=latest, commands=commands, grid=self._grid)
