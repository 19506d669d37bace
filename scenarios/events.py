"""Scenario events during a lockstep run: when a trigger holds, change the world or inject a fault.

An EventEngine is a step hook of sim.scenario.ScenarioRunner: after each simulator step it checks each
event's trigger (all of `at_s`, `near`, `mission_state`, `skill_active`, `message` that are given, then
`after_s`), fires it once, and acts on the simulator (objects and people, sim/node.py SimCore) or on the
run's faults (sim/faults.py). Every firing is logged on the bus (`log`, name "scenario"), so a recording
says what happened when. Points are in the mission's map frame unless an event says `frame: world`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from foxglove_schemas_protobuf.Log_pb2 import Log

from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import nanoseconds
from scenarios.match import matches
from sim.actors import Actor
from sim.world import Box, Cylinder

if TYPE_CHECKING:
    from sim.node import Truth
    from sim.scenario import ScenarioRunner

_OPERATOR_ACTIONS = {"start": m.OperatorCommand.START, "pause": m.OperatorCommand.PAUSE,
                     "resume": m.OperatorCommand.RESUME, "abort": m.OperatorCommand.ABORT,
                     "set_goal": m.OperatorCommand.SET_GOAL}


class EventError(RuntimeError):
    """An event that cannot be carried out (e.g. removing an object the world does not have)."""


@dataclass
class _Pending:
    spec: dict[str, Any]
    index: int
    heard: bool = False  # a `message` trigger's message has been seen
    held_since_ns: int | None = None  # the conditions first held (for after_s)
    fired: bool = False


@dataclass
class FiredEvent:
    t_s: float
    name: str
    action: str


@dataclass
class EventEngine:
    events: tuple[dict[str, Any], ...]
    fired: list[FiredEvent] = field(default_factory=list)
    _pending: list[_Pending] = field(default_factory=list)
    _restarts: list[tuple[int, str]] = field(default_factory=list)  # (sim time ns, node)
    _listening: bool = False

    def __post_init__(self) -> None:
        self._pending = [_Pending(spec, i) for i, spec in enumerate(self.events)]
        self._start = (0.0, 0.0, 1.0, 0.0)
        self._start_yaw = 0.0

    # --- the step hook -------------------------------------------------------------------------
    def __call__(self, runner: ScenarioRunner, truth: Truth) -> None:
        if not self._listening:  # the first step: the run's world gives the map frame
            runner.listeners.append(self._hear)
            self._listening = True
            x, y, yaw = runner.world.start_pose
            self._start = (x, y, math.cos(yaw), math.sin(yaw))
            self._start_yaw = yaw
        now = truth.stamp_ns
        for due_ns, node in list(self._restarts):
            if now >= due_ns:
                self._restarts.remove((due_ns, node))
                runner.faults.restart(node)
                self._log(runner, now, f"node '{node}' restarted")
        for event in self._pending:
            if event.fired:
                continue
            if event.held_since_ns is None:  # once held, an after_s delay runs on whatever happens
                if not self._holds(event, runner, truth):
                    continue
                event.held_since_ns = now
            delay = nanoseconds(float(event.spec.get("when", {}).get("after_s", 0.0)))
            if now - event.held_since_ns >= delay:
                event.fired = True
                self._fire(event, runner, now)

    def _hear(self, topic: str, msg: object, now_ns: int) -> None:
        for event in self._pending:
            trigger = event.spec.get("when", {}).get("message")
            if trigger is not None and not event.heard and topic == trigger["topic"] and \
                    matches(msg, trigger.get("where")):
                event.heard = True

    def _holds(self, event: _Pending, runner: ScenarioRunner, truth: Truth) -> bool:
        when = event.spec.get("when", {})
        t_s = truth.stamp_ns / 1e9
        if "at_s" in when and t_s < float(when["at_s"]):
            return False
        if "near" in when:
            near = when["near"]
            px, py = near["point"]
            rx, ry = truth.robot_world[:2] if near.get("frame") == "world" else truth.robot_map[:2]
            if math.hypot(rx - px, ry - py) > float(near["radius_m"]):
                return False
        status = runner.last_status
        if "mission_state" in when:
            if status is None or m.MissionStatus.State.Name(status.state).lower() != when["mission_state"]:
                return False
        if "skill_active" in when:
            active = [name.strip() for name in status.active_skill.split(",")] if status is not None else []
            if when["skill_active"] not in active:
                return False
        return not ("message" in when and not event.heard)

    # --- actions -------------------------------------------------------------------------------
    def _fire(self, event: _Pending, runner: ScenarioRunner, now_ns: int) -> None:
        (action, args), = event.spec["do"].items()
        name = event.spec.get("name") or f"event {event.index + 1}"
        try:
            text = self._act(action, args, runner, now_ns)
        except (KeyError, ValueError) as exc:
            raise EventError(f"{name} ({action}) at t={now_ns / 1e9:.2f} s: {exc}") from None
        self.fired.append(FiredEvent(now_ns / 1e9, name, action))
        self._log(runner, now_ns, f"{name}: {text}")

    def _act(self, action: str, args: dict[str, Any], runner: ScenarioRunner, now_ns: int) -> str:
        sim = runner.sim
        faults = runner.faults
        for_ns = nanoseconds(float(args["for_s"])) if "for_s" in args else None
        if action == "spawn_box":
            x, y = self._world_xy(args["centre"], args)
            box = Box(args["name"], (x, y), (float(args["size"][0]), float(args["size"][1])), float(args["height_m"]),
                      float(args.get("z_min_m", 0.0)), self._world_yaw(math.radians(float(args.get("yaw_deg", 0.0))),
                                                                      args),
                      args.get("texture", "cabinet"), 7)
            sim.add_box(box)
            return f"box '{box.name}' appears at ({x:.2f}, {y:.2f}) in the world frame"
        if action == "spawn_cylinder":
            x, y = self._world_xy(args["centre"], args)
            sim.add_cylinder(Cylinder(args["name"], (x, y), float(args["radius_m"]), float(args["height_m"]),
                                      float(args.get("z_min_m", 0.0)), args.get("texture", "metal"), 7))
            return f"cylinder '{args['name']}' appears at ({x:.2f}, {y:.2f}) in the world frame"
        if action == "actor":
            path = tuple(self._world_xy(p, args) for p in args["path"])
            actor = Actor(args["name"], path, float(args["speed_mps"]), radius_m=float(args.get("radius_m", 0.25)),
                          height_m=float(args.get("height_m", 1.7)), start_s=now_ns / 1e9,
                          mode=args.get("mode", "once"))
            sim.add_actor(actor)
            return f"person '{actor.name}' starts walking {len(path)} waypoints at {actor.speed_mps:.2f} m/s"
        if action == "move":
            x, y = self._world_xy(args["to"], args)
            yaw = args.get("yaw_deg")
            sim.move_object(args["name"], (x, y), None if yaw is None else
                            math.degrees(self._world_yaw(math.radians(float(yaw)), args)))
            return f"'{args['name']}' moved to ({x:.2f}, {y:.2f}) in the world frame"
        if action == "remove":
            sim.remove_object(args["name"])
            return f"'{args['name']}' removed"
        if action == "cover_camera":
            faults.cover(now_ns, nanoseconds(float(args["for_s"])))
            return f"the lens is covered for {float(args['for_s']):.1f} s"
        if action == "kill_node":
            faults.kill(args["node"])
            if "restart_after_s" in args:
                self._restarts.append((now_ns + nanoseconds(float(args["restart_after_s"])), args["node"]))
                return f"node '{args['node']}' killed; restart in {float(args['restart_after_s']):.1f} s"
            return f"node '{args['node']}' killed"
        if action == "restart_node":
            faults.restart(args["node"])
            return f"node '{args['node']}' restarted"
        if action == "drop_topic":
            faults.drop(args["topic"], now_ns, for_ns)
            return f"'{args['topic']}' dropped" + _lasting(args)
        if action == "delay_topic":
            faults.delay(args["topic"], nanoseconds(float(args["by_s"])), now_ns, for_ns)
            return f"'{args['topic']}' delayed by {float(args['by_s']):.2f} s" + _lasting(args)
        if action == "skew_clock":
            faults.skew(args["node"], nanoseconds(float(args["by_s"])), now_ns, for_ns)
            return f"node '{args['node']}' clock off by {float(args['by_s']):+.2f} s" + _lasting(args)
        if action == "operator":
            command = m.OperatorCommand(action=_OPERATOR_ACTIONS[args["action"]], reason=args.get("reason", ""),
                                        sender="scenario", request_id=f"scenario-{len(self.fired) + 1}")
            if "goal" in args:
                command.goal.x, command.goal.y = (float(v) for v in args["goal"])
            runner.operator(command)
            return f"operator command '{args['action']}'"
        raise ValueError(f"unknown action '{action}'")

    def _world_xy(self, point: Any, args: dict[str, Any]) -> tuple[float, float]:
        """A point of the event in the world frame (the simulator's)."""
        px, py = float(point[0]), float(point[1])
        if args.get("frame") == "world":
            return px, py
        x0, y0, c, s = self._start
        return x0 + c * px - s * py, y0 + s * px + c * py

    def _world_yaw(self, yaw: float, args: dict[str, Any]) -> float:
        return yaw if args.get("frame") == "world" else yaw + self._start_yaw

    def _log(self, runner: ScenarioRunner, now_ns: int, text: str) -> None:
        line = Log(level=Log.INFO, message=f"scenario: {text}", name="scenario")
        line.timestamp.FromNanoseconds(now_ns)
        runner.publish_log(line, now_ns)


def _lasting(args: dict[str, Any]) -> str:
    return f" for {float(args['for_s']):.1f} s" if "for_s" in args else " until the end of the run"
