"""What skills share during a tick: inputs, time, blackboard and the outputs they produce.

Skills write their command, path and perception requests here; the executive publishes them after the
tick. A tick that sets no command sends zero: the safe default (docs/architecture.md, Safety).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from skills import keys
from skills.control.motion import MotionMemory
from skills.inputs import InputSnapshot

if TYPE_CHECKING:  # skills.base imports this module
    from skills.base import Skill


_JSON = json.JSONEncoder(sort_keys=True)
"""What json.dumps(value, sort_keys=True) uses, made once: a blackboard write records its value's JSON."""


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return np.round(value, 3).tolist()
    if isinstance(value, (float, np.floating)):
        return round(float(value), 4)
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (np.integer,)):
        return int(value)
    return value


def _float_json(value: float) -> str:
    """What the encoder writes for a float of `_jsonable`: the repr of the rounded value (NaN and infinity aside)."""
    rounded = round(value, 4)
    return float.__repr__(rounded) if math.isfinite(rounded) else _JSON.encode(rounded)


def _encode(value: Any) -> str:
    """``_JSON.encode(_jsonable(value))``, with a float and a pair of floats written directly.

    The follower writes those every tick (cross-track, carrot, free distance); the general encoder
    sets itself up anew on every call, which costs more than the writing.
    """
    kind = type(value)
    if kind is float:
        return _float_json(value)
    if kind is tuple and len(value) == 2 and type(value[0]) is float and type(value[1]) is float:
        return f"[{_float_json(value[0])}, {_float_json(value[1])}]"
    return _JSON.encode(_jsonable(value))


class PortError(RuntimeError):
    """A skill read or wrote a blackboard key its spec does not declare (a programming error).

    Raised inside the skill's tick, so the executive fails the mission with this text, names the skill and
    its mission line, and sends zero - and a test that ticks the skill sees it at once.
    """


@dataclass(frozen=True)
class Ports:
    """The blackboard keys one skill node may read and write, from its spec (`register_skill`).

    declared False: the spec says nothing, so every key is refused.
    """

    skill: str
    node: str
    reads: tuple[str, ...]
    writes: tuple[str, ...]
    declared: bool = True

    def allows(self, access: str, key: str) -> bool:
        return key in (self.reads if access == "read" else self.writes)

    def refusal(self, access: str, key: str) -> str:
        verb = "reads" if access == "read" else "writes"
        node = f" (node {self.node!r})" if self.node and self.node != self.skill else ""
        if not self.declared:
            return (f"skill {self.skill!r}{node} {verb} blackboard key {key!r} but declares no blackboard ports: "
                    f"add reads=(...), writes=(...) to register_skill({self.skill!r}, ...)")
        declared = ", ".join(self.reads if access == "read" else self.writes) or "nothing"
        return (f"skill {self.skill!r}{node} {verb} blackboard key {key!r}, which it does not declare "
                f"(it {verb} {declared}): add it to {verb}=(...) in register_skill({self.skill!r}, ...)")


class Blackboard:
    """Key-value state shared by skills, with the changes of each tick recorded for snapshots.

    While a skill runs (its tick and its stop, see skills.base.Skill) its declared ports are in force: a
    `get` of a key it does not read, or a `set`/`delete` of a key it does not write, raises PortError.
    Outside any skill - the executive applying an operator SET_GOAL, building the status, taking the
    changes; tests and tools inspecting the board - every key is open. The check touches neither the
    values nor the recorded changes, so snapshots are what they were without it.
    """

    def __init__(self) -> None:
        self._data: dict[str, Any] = {}
        self._changes: dict[str, str] = {}
        self._ports: list[Ports] = []  # the running skill's ports on top (a stop inside a tick nests)
        self.trace: set[tuple[str, str, str]] | None = None
        """When a set: every access a skill makes is added as (skill, "read" or "write", key)."""

    def ports(self, ports: Ports) -> "_PortsHeld":
        """Hold every access to `ports` until the block ends (skills.base.Skill wraps tick and stop)."""
        return _PortsHeld(self._ports, ports)

    def _check(self, access: str, key: str) -> None:
        if not self._ports:
            return  # the executive itself
        ports = self._ports[-1]
        if not ports.allows(access, key):
            raise PortError(ports.refusal(access, key))
        if self.trace is not None:
            self.trace.add((ports.skill, access, key))

    def get(self, key: str, default: Any = None) -> Any:
        self._check("read", key)
        return self._data.get(key, default)

    def set(self, key: str, value: Any) -> None:
        self._check("write", key)
        self._data[key] = value
        self._changes[key] = _encode(value)

    def delete(self, key: str) -> None:
        self._check("write", key)
        if key in self._data:
            del self._data[key]
            self._changes[key] = "null"

    def take_changes(self) -> dict[str, str]:
        changes, self._changes = self._changes, {}
        return changes

    def as_json(self) -> dict[str, str]:
        return {k: _JSON.encode(_jsonable(v)) for k, v in sorted(self._data.items())}


class _PortsHeld:
    """`Blackboard.ports` as a plain context manager: entered around every skill's tick and stop."""

    __slots__ = ("_stack", "_ports")

    def __init__(self, stack: list[Ports], ports: Ports) -> None:
        self._stack, self._ports = stack, ports

    def __enter__(self) -> None:
        self._stack.append(self._ports)

    def __exit__(self, *exc: object) -> None:
        self._stack.pop()


@dataclass
class TickOutputs:
    """What one tick produced; the executive publishes it in this order after the tick."""

    speed_mps: float = 0.0
    yaw_rate_rps: float = 0.0
    command_source: str = ""
    paths: list[m.PlannedPath] = field(default_factory=list)
    perception: list[m.PerceptionControl] = field(default_factory=list)
    logs: list[tuple[str, str]] = field(default_factory=list)


class ExecutiveContext:
    """Handed to every skill at construction; its `inputs` and `out` are replaced every tick."""

    def __init__(self, mission_name: str = "", control_period_s: float = 1.0 / 15.0) -> None:
        self.mission_name = mission_name
        self.control_period_s = control_period_s
        self.blackboard = Blackboard()
        self.inputs = InputSnapshot(now_ns=0)
        self.out = TickOutputs()
        self.counters: dict[str, int] = {"replans": 0, "rate_pauses": 0, "tracking_stops": 0}
        self.current_skill: Skill | None = None  # the skill being ticked (set by skills.base.Skill.tick)
        self.motion = MotionMemory()  # trail and dead-reckoned pose, updated before every tick
        self.cache: dict[str, Any] = {}  # per-grid derived data (the costmap) shared by skills

    def observe_motion(self) -> None:
        """Feed this tick's pose, tracking and odometry to the motion memory (before the tree ticks)."""
        i = self.inputs
        self.motion.observe(i.now_ns, i.robot_xy_yaw(), i.tracked(), i.odometry())

    @property
    def now_ns(self) -> int:
        return self.inputs.now_ns

    @property
    def now_s(self) -> float:
        return self.inputs.now_ns / 1e9

    def drive(self, speed_mps: float, yaw_rate_rps: float, source: str) -> None:
        if not (math.isfinite(speed_mps) and math.isfinite(yaw_rate_rps)):
            raise ValueError(f"{source} produced a non-finite command ({speed_mps}, {yaw_rate_rps})")
        self.out.speed_mps = float(speed_mps)
        self.out.yaw_rate_rps = float(yaw_rate_rps)
        self.out.command_source = source

    def request_perception(self, action: m.PerceptionControl.Action, reason: str) -> None:
        msg = m.PerceptionControl(action=action, reason=reason, requester="executive")
        msg.timestamp.FromNanoseconds(self.now_ns)
        self.out.perception.append(msg)

    def publish_path(self, msg: m.PlannedPath) -> None:
        self.out.paths.append(msg)

    def log(self, level: str, text: str) -> None:
        self.out.logs.append((level, text))

    def goal(self) -> tuple[float, float] | None:
        g = self.blackboard.get(keys.GOAL)
        return None if g is None else (float(g[0]), float(g[1]))
