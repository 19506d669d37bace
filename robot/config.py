"""The robot's system YAML: camera, LCM link, reference scale, limits, Zenoh endpoints, robot name.

Every value is checked before anything starts; an error names file:line:column, the key, what was
expected and, for a misspelt key, the nearest valid one. Defaults are the thesis' values,
so an empty file is a valid config for the real SK8O with a peer bus on loopback.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError

from bus.config import BusConfig, BusConfigError
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_DPS
from common.yamlpos import did_you_mean, node_position, problem_position
from robot.arbiter import ArbiterLimits
from robot.bridge import DEFAULT_LCM_URL, JoystickScale, LcmChannels, ReferenceScale, ScaleConfigError
from robot.realsense import RealSenseSettings


class RobotConfigError(ValueError):
    """A robot config value that cannot be used; ``str()`` is the whole message for the user."""

    def __init__(self, path: str, line: int, column: int, key: str, message: str) -> None:
        self.path, self.line, self.column, self.key, self.message = path, line, column, key, message
        super().__init__(f"{path}:{line}:{column}: {key}: {message}")


@dataclass(frozen=True)
class F:
    """One setting: kind ("number", "int", "bool", "text", "texts", "path"), default, range."""

    kind: str
    default: Any
    lo: float | None = None
    hi: float | None = None
    optional: bool = False  # None allowed


SPEC: dict[str, dict[str, F]] = {
    "camera": {
        "enabled": F("bool", True),
        "serial": F("text", None, optional=True),
        "width": F("int", 640, 16, 1920),
        "height": F("int", 480, 16, 1080),
        "fps": F("int", 15, 1, 90),
        "recording": F("path", None, optional=True),
        "realtime": F("bool", True),
        "timeout_s": F("number", 1.0, 0.05, 30.0),
        "require_usb3": F("bool", True),
    },
    "lcm": {
        "url": F("text", DEFAULT_LCM_URL),
        "motion_ref_channel": F("text", LcmChannels.motion_ref),
        "joystick_channel": F("text", LcmChannels.joystick),
        "robot_state_channel": F("text", LcmChannels.robot_state),
        "record": F("path", None, optional=True),
    },
    "bridge": {
        "rate_hz": F("number", 15.0, 1.0, 200.0),
        "silence_s": F("number", 0.3, 0.05, 5.0),
        "watch": F("texts", ("arbiter", "executive", "slam")),
        "pose_timeout_s": F("number", 0.3, 0.05, 5.0),
    },
    "scale": {name: F("number", getattr(ReferenceScale, name), *ReferenceScale.RANGES[name])
              for name in ReferenceScale.RANGES},
    "joystick": {
        "max_speed_mps": F("number", MAX_SPEED_MPS, 0.0, 3.0),
        "max_yaw_rate_dps": F("number", MAX_YAW_RATE_DPS, 0.0, 360.0),
        "deadzone": F("number", 0.05, 0.0, 0.9),
        "estop_button": F("int", 1, 0, 127),
        "clear_button": F("int", 7, 0, 127),
    },
    "limits": {
        "max_speed_mps": F("number", MAX_SPEED_MPS, 0.0, 3.0),
        "max_yaw_rate_dps": F("number", MAX_YAW_RATE_DPS, 0.0, 360.0),
    },
    "arbiter": {
        "watchdog_s": F("number", 0.3, 0.05, 5.0),
        "manual_hold_s": F("number", 0.5, 0.0, 10.0),
        "rate_hz": F("number", 15.0, 1.0, 200.0),
        "pose_timeout_s": F("number", 0.3, 0.05, 5.0),
    },
}
TOP_LEVEL = ("robot", "bus", *SPEC)
BUS_KEYS = tuple(k for k in BusConfig.known_keys() if k != "robot")  # incl. tls, access_control


@dataclass(frozen=True)
class RobotConfig:
    """Everything the robot-side nodes need, validated."""

    robot: str = "sk8o"
    bus: BusConfig = field(default_factory=BusConfig)
    camera: RealSenseSettings | None = field(default_factory=RealSenseSettings)
    lcm_url: str = DEFAULT_LCM_URL
    channels: LcmChannels = field(default_factory=LcmChannels)
    lcm_record: Path | None = None
    scale: ReferenceScale = field(default_factory=ReferenceScale)
    joystick: JoystickScale = field(default_factory=JoystickScale)
    limits: ArbiterLimits = field(default_factory=ArbiterLimits)
    bridge_rate_hz: float = 15.0
    silence_s: float = 0.3
    watch: tuple[str, ...] = ("arbiter", "executive", "slam")
    bridge_pose_timeout_s: float = 0.3
    watchdog_s: float = 0.3
    pose_timeout_s: float = 0.3
    manual_hold_s: float = 0.5
    arbiter_rate_hz: float = 15.0
    source: str = "<defaults>"


class _Reader:
    def __init__(self, path: str, base_dir: Path) -> None:
        self.path = path
        self.base_dir = base_dir

    def fail(self, node: Any, key: Any, where: str, message: str) -> RobotConfigError:
        return RobotConfigError(self.path, *node_position(node, key), where, message)

    def keys(self, node: Any, allowed: tuple[str, ...], where: str, parent: Any, parent_key: Any) -> CommentedMap:
        if node is None:
            return CommentedMap()
        if not isinstance(node, CommentedMap):
            raise self.fail(parent, parent_key, where or "(top level)", f"expected a mapping, got {node!r}")
        for key in node:
            if key not in allowed:
                name = f"{where}.{key}" if where else str(key)
                raise self.fail(node, key, name, f"unknown key, expected one of {', '.join(allowed)}"
                                f"{did_you_mean(str(key), allowed)}")
        return node

    def section(self, doc: CommentedMap, name: str) -> dict[str, Any]:
        spec = SPEC[name]
        node = self.keys(doc.get(name), tuple(spec), name, doc, name)
        return {key: self.value(node, key, f"{name}.{key}", f) for key, f in spec.items()}

    def value(self, node: CommentedMap, key: str, where: str, f: F) -> Any:
        if key not in node:
            return f.default
        v = node[key]
        if v is None and f.optional:
            return None
        bad = lambda what: self.fail(node, key, where, f"expected {what}, got {v!r}")  # noqa: E731
        if f.kind in ("number", "int"):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or (f.kind == "int" and not isinstance(v, int)):
                raise bad("an integer" if f.kind == "int" else "a number")
            if not math.isfinite(v) or (f.lo is not None and v < f.lo) or (f.hi is not None and v > f.hi):
                raise bad(f"a number in [{f.lo:g}, {f.hi:g}]")
            return int(v) if f.kind == "int" else float(v)
        if f.kind == "bool":
            if not isinstance(v, bool):
                raise bad("true or false")
            return v
        if f.kind in ("text", "path"):
            if not isinstance(v, str) or not v:
                raise bad("a non-empty string")
            if f.kind == "path":
                p = Path(v).expanduser()
                return p if p.is_absolute() else self.base_dir / p
            return v
        if f.kind == "texts":
            if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
                raise bad("a list of names")
            return tuple(v)
        raise AssertionError(f"unknown setting kind {f.kind}")

    def bus(self, doc: CommentedMap, robot: str) -> BusConfig:
        node = self.keys(doc.get("bus"), BUS_KEYS, "bus", doc, "bus")
        data = {k: _plain(v) for k, v in node.items()}
        try:
            return BusConfig.from_dict({**data, "robot": robot}, self.base_dir)
        except (BusConfigError, TypeError) as exc:
            bad_key = next((k for k in node if str(node[k]) in str(exc)), None)
            raise self.fail(node if bad_key else doc, bad_key or "bus", f"bus.{bad_key}" if bad_key else "bus",
                            str(exc)) from None


def _plain(value: Any) -> Any:
    """ruamel's commented containers as plain lists and dicts (the bus config's tls section is one)."""
    if isinstance(value, CommentedSeq):
        return [_plain(v) for v in value]
    if isinstance(value, CommentedMap):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def parse_robot_config(text: str, path: str = "<robot config>", base_dir: Path | None = None) -> RobotConfig:
    """Validate a robot config document; relative paths are taken from ``base_dir``."""
    try:
        doc = YAML(typ="rt").load(text)
    except MarkedYAMLError as exc:
        line, col = problem_position(exc)
        raise RobotConfigError(path, line, col, "(yaml)", f"not valid YAML: {exc.problem or exc}") from None
    r = _Reader(path, base_dir or Path.cwd())
    doc = r.keys(doc, TOP_LEVEL, "", None, None)
    robot = doc.get("robot", "sk8o")
    if not isinstance(robot, str) or not robot or "/" in robot or "*" in robot:
        raise r.fail(doc, "robot", "robot", f"expected a name without / or *, got {robot!r}")
    s = {name: r.section(doc, name) for name in SPEC}
    try:
        scale = ReferenceScale.from_dict(s["scale"])
    except ScaleConfigError as exc:
        raise r.fail(doc, "scale", "scale", str(exc)) from None
    cam = s["camera"]
    camera = None
    if cam.pop("enabled"):
        camera = RealSenseSettings(**cam)
    return RobotConfig(
        robot=robot,
        bus=r.bus(doc, robot),
        camera=camera,
        lcm_url=s["lcm"]["url"],
        channels=LcmChannels(s["lcm"]["motion_ref_channel"], s["lcm"]["joystick_channel"],
                             s["lcm"]["robot_state_channel"]),
        lcm_record=s["lcm"]["record"],
        scale=scale,
        joystick=JoystickScale(s["joystick"]["max_speed_mps"], math.radians(s["joystick"]["max_yaw_rate_dps"]),
                               s["joystick"]["deadzone"], int(s["joystick"]["estop_button"]),
                               int(s["joystick"]["clear_button"])),
        limits=ArbiterLimits(s["limits"]["max_speed_mps"], math.radians(s["limits"]["max_yaw_rate_dps"])),
        bridge_rate_hz=s["bridge"]["rate_hz"],
        silence_s=s["bridge"]["silence_s"],
        watch=s["bridge"]["watch"],
        bridge_pose_timeout_s=s["bridge"]["pose_timeout_s"],
        watchdog_s=s["arbiter"]["watchdog_s"],
        pose_timeout_s=s["arbiter"]["pose_timeout_s"],
        manual_hold_s=s["arbiter"]["manual_hold_s"],
        arbiter_rate_hz=s["arbiter"]["rate_hz"],
        source=path,
    )


def load_robot_config(path: str | Path) -> RobotConfig:
    """Read and validate a robot config file."""
    path = Path(path)
    if not path.is_file():
        raise RobotConfigError(str(path), 1, 1, "(file)", "no such robot config file")
    return parse_robot_config(path.read_text(), str(path), path.parent)
