"""The executive as a bus node: snapshot inputs, tick at 15 Hz on the node clock, publish the results.

`ExecutivePublisher` is shared with the lockstep simulation driver, which ticks the same `Executive`
itself and publishes through it, so live and simulated runs put identical messages on the bus.
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any, Callable, Iterable

from foxglove_schemas_protobuf.Log_pb2 import Log
from google.protobuf.message import Message

from bus import Bus, Clock, Node
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import SimClock, nanoseconds
from common.received import Received
from common.run_metadata import DEFAULT_TICK_RATE_HZ
from executive.inputs import INPUT_TOPICS, InputCollector
from executive.mission.model import Mission
from executive.runtime import Executive, TickResult
from skills.planning.kernels import warm_up as warm_up_planner

log = logging.getLogger("sk8o.executive")

_LOG_LEVELS = {"debug": Log.DEBUG, "info": Log.INFO, "warning": Log.WARNING, "error": Log.ERROR}
STATUS_PERIOD_NS = 1_000_000_000


class BusInputs(InputCollector):
    """An InputCollector fed by the node's subscriptions."""

    def __init__(self, node: Node, topics: Iterable[str] = INPUT_TOPICS) -> None:
        super().__init__()
        self.on_refused = node.refuse
        self.pose_arrived = threading.Event()  # set by every accepted slam/pose: a tick can decide on it now
        for t in topics:  # a grid from a sender that may not publish one is refused and counted
            node.subscribe(t, self._offer_pose if t == "slam/pose" else self.offer, only_senders=True)

    def _offer_pose(self, received: Received) -> None:
        self.offer(received)
        self.pose_arrived.set()


class ExecutivePublisher:
    """Publishes one tick's results in a fixed order: paths, perception requests, command, tree, status."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self._last_status_ns: int | None = None
        for t in ("plan/path", "perception/control", "cmd/auto", "executive/tree", "executive/status", "log"):
            node.publisher(t)

    def publish(self, result: TickResult, heard: Callable[[str, Message], None] | None = None) -> None:
        """``heard(topic, msg)`` is told of every message as it is published (a lockstep run's listeners)."""
        now = result.command.timestamp.ToNanoseconds()
        n = self.node

        def send(topic: str, msg: Message) -> None:
            n.publish(topic, msg, now)
            if heard is not None:
                heard(topic, msg)

        for path in result.outputs.paths:
            send("plan/path", path)
        for request in result.outputs.perception:
            send("perception/control", request)
        send("cmd/auto", result.command)
        send("executive/tree", result.snapshot)
        for reply in result.replies[:-1]:  # verdicts a later command of the same tick replaced
            earlier = m.MissionStatus()
            earlier.CopyFrom(result.status)
            send("executive/status", reply.fill(earlier))
        # A verdict counts as a change (Executive.tick), so the sender gets its answer at once.
        if (result.status_changed or self._last_status_ns is None
                or now - self._last_status_ns >= STATUS_PERIOD_NS):
            send("executive/status", result.status)
            self._last_status_ns = now
        for level, text in result.outputs.logs:
            line = Log(level=_LOG_LEVELS.get(level, Log.INFO), message=text, name="executive")
            line.timestamp.FromNanoseconds(now)
            send("log", line)

    def publish_stop(self, executive: Executive, reason: str, now_ns: int) -> None:
        """Zero command and a final status, when the executive stops for any reason."""
        zero = m.VelocityCommand(source="executive:stopped")
        zero.timestamp.FromNanoseconds(now_ns)
        self.node.publish("cmd/auto", zero, now_ns)
        status = m.MissionStatus(mission=executive.mission.name, tick=executive.tick_count,
                                 state=executive.state if executive.finished else m.MissionStatus.ABORTED,
                                 reason=executive.reason if executive.finished else reason)
        status.timestamp.FromNanoseconds(now_ns)
        if executive.last_reply is not None:
            executive.last_reply.fill(status)
        self.node.publish("executive/status", status, now_ns)


class ExecutiveNode(Node):
    """`sk8o node executive MISSION`: the mission tree ticked at ``rate_hz`` on the node clock."""

    def __init__(self, mission: Mission, bus: Bus | None = None, clock: Clock | None = None,
                 rate_hz: float = DEFAULT_TICK_RATE_HZ, owns_bus: bool | None = None) -> None:
        super().__init__("executive", bus, clock, owns_bus)
        self.period_s = 1.0 / rate_hz
        self.executive = Executive(mission, control_period_s=self.period_s)
        warm_up_planner()  # compile the search kernels now, not inside the first control period
        self.inputs = BusInputs(self)
        self.out = ExecutivePublisher(self)
        self.tick_overruns = 0
        self.last_tick_ms = 0.0

    def tick_once(self) -> TickResult:
        snapshot = self.inputs.take(self.clock.now_ns())
        t0 = time.perf_counter()
        result = self.executive.tick(snapshot)
        self.last_tick_ms = (time.perf_counter() - t0) * 1e3
        if self.last_tick_ms > self.period_s * 1e3:
            self.tick_overruns += 1
        result.status.tick_overruns = self.tick_overruns
        self.out.publish(result)
        return result

    def start(self) -> None:
        """Tick on the node clock. On live time a new pose triggers the tick at once (ticks at least
        half a period apart), so a decision follows its camera frame by SLAM's latency, not by up to
        a whole timer period more; without poses the timer ticks every period (1.5 periods after a
        tick on a pose). Simulated clocks tick on the plain timer: deterministic, as lockstep needs."""
        if isinstance(self.clock, SimClock):
            self.every(self.period_s, self.tick_once, name="tick")
            return
        th = threading.Thread(target=self._tick_on_pose, name="executive:tick", daemon=True)
        th.start()
        self._threads.append(th)

    def _tick_on_pose(self) -> None:
        period_ns = nanoseconds(self.period_s)
        deadline_ns = self.clock.now_ns() + period_ns
        last_ns = deadline_ns - 2 * period_ns  # the first pose ticks at once
        pose = self.inputs.pose_arrived
        pending = False  # a pose came that no tick has seen yet
        while not self.stop_event.is_set():
            wake_ns = last_ns + period_ns // 2 if pending else deadline_ns
            if pose.wait(min(max((wake_ns - self.clock.now_ns()) / 1e9, 0.0), 0.5)):
                pose.clear()
                pending = True
            if self.stop_event.is_set():
                break
            now = self.clock.now_ns()
            if not (now >= deadline_ns or (pending and now - last_ns >= period_ns // 2)):
                continue
            try:
                self.tick_once()
            except Exception as exc:  # noqa: BLE001 - counted like a timer's error; the loop goes on
                self._stats["timer:tick"].callback_errors += 1
                self._report("timer:tick", f"{type(exc).__name__}: {exc}")
            if self.clock.now_ns() > deadline_ns + period_ns:
                self.timer_overruns += 1
            # After a tick on a pose, wait half a period longer for the next pose before ticking on the
            # timer: a pose a little late then still gets its own tick instead of waiting behind one.
            deadline_ns = now + (period_ns * 3 // 2 if pending else period_ns)
            pending = False
            last_ns = now

    def close(self) -> None:
        if not self.bus._closed:
            try:
                self.out.publish_stop(self.executive, "executive stopped", self.clock.now_ns())
            except Exception as exc:  # noqa: BLE001 - closing anyway
                log.warning("could not publish the final stop: %s", exc)
        super().close()

    def overruns(self) -> int:
        """Ticks longer than the period (a slow tick also makes the timer late: counted once)."""
        return max(self.tick_overruns, self.timer_overruns)

    def stats(self) -> dict:
        s: dict[str, Any] = super().stats()
        s["executive"] = {"ticks": self.executive.tick_count, "tick_overruns": self.tick_overruns,
                          "last_tick_ms": round(self.last_tick_ms, 3)}
        return s
