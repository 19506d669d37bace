"""SK8O's physical parameters as the simulator uses them, from a robot YAML with defaults.

Defaults look like the real robot (the thesis): 0.32 m wide (footprint radius 0.16 m), the D455
0.45 m above the floor looking forward and about 10 degrees down. The lag and pitch numbers
describe the LQR-balanced response to velocity and yaw-rate references.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap
from ruamel.yaml.error import MarkedYAMLError

from common.geometry import R_BODY_OPTICAL, make_transform, rot_y
from common.yamlpos import did_you_mean, node_position, problem_position

DEFAULT_ROBOT_YAML = Path(__file__).resolve().parent / "robot.yaml"


class RobotParamsError(ValueError):
    """A robot YAML that cannot be used; ``str()`` says file:line:column, key and what was expected."""


@dataclass(frozen=True)
class RobotParams:
    width_m: float = 0.32
    radius_m: float = 0.16  # footprint circle for collisions
    body_height_m: float = 0.60  # obstacles entirely above this do not touch the robot
    axle_height_m: float = 0.08  # the body pitches about the wheel axle
    camera_height_m: float = 0.45  # optical centre above the floor when upright
    camera_forward_m: float = 0.0  # optical centre ahead of the axle when upright
    camera_pitch_deg: float = 10.0  # mount pitch, positive = looking down
    speed_tau_s: float = 0.35  # first-order lag of forward speed behind its reference
    yaw_rate_tau_s: float = 0.15  # first-order lag of yaw rate behind its reference
    pitch_natural_hz: float = 1.2  # balancing loop: pitch follows the lean it needs ...
    pitch_damping_ratio: float = 0.25  # ... with this damping (< 1: overshoot)
    pitch_gain: float = 1.0  # lean = gain * atan(acceleration / g)
    roll_noise_deg: float = 0.3  # standard deviation of the roll wobble
    roll_tau_s: float = 0.4
    slip_noise_fraction: float = 0.02  # wheel slip: speed error standard deviation, fraction
    yaw_rate_noise_rps: float = 0.004
    max_speed_mps: float = 0.6  # what the motors can do, whatever the reference says
    max_yaw_rate_rps: float = 2.0
    substep_s: float = 0.005  # integration step inside one call to step()

    def R_body_camera(self) -> np.ndarray:
        """Optical camera frame -> body frame (x forward, y left, z up), with the mount pitch."""
        return rot_y(math.radians(self.camera_pitch_deg)) @ R_BODY_OPTICAL

    def T_body_camera(self) -> np.ndarray:
        """Camera pose in the body frame, whose origin is the wheel axle's midpoint."""
        return make_transform(self.R_body_camera(),
                              (self.camera_forward_m, 0.0, self.camera_height_m - self.axle_height_m))

    @classmethod
    def load(cls, path: str | Path = DEFAULT_ROBOT_YAML) -> "RobotParams":
        """Parameters from a YAML of ``key: number`` (any subset; the rest keep their defaults)."""
        path = Path(path)
        try:
            doc = YAML(typ="rt").load(path.read_text())
        except MarkedYAMLError as exc:
            line, col = problem_position(exc)
            raise RobotParamsError(f"{path}:{line}:{col}: yaml: {exc.problem}") from None
        except OSError as exc:
            raise RobotParamsError(f"{path}:0:0: robot: cannot read file ({exc.strerror})") from None
        if doc is None:
            return cls()
        if not isinstance(doc, CommentedMap):
            raise RobotParamsError(f"{path}:1:1: robot: expected a mapping of parameter: number")
        names = [f.name for f in dataclasses.fields(cls)]
        values = {}
        for key in doc:
            line, col = node_position(doc, key)
            if key not in names:
                raise RobotParamsError(f"{path}:{line}:{col}: {key}: unknown parameter{did_you_mean(str(key), names)}")
            value = doc[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise RobotParamsError(f"{path}:{line}:{col}: {key}: expected a finite number, got {value!r}")
            if value < 0 and key not in ("camera_pitch_deg", "camera_forward_m"):
                raise RobotParamsError(f"{path}:{line}:{col}: {key}: expected a number >= 0, got {value}")
            values[key] = float(value)
        return cls(**values)
