"""SK8O's balanced response to its motor references, as the camera experiences it.

The robot's own LQR controller is not simulated; its closed-loop behaviour is:
- forward speed and yaw rate follow their references with first-order lags;
- the body leans by atan(a / g) to accelerate (forward, positive pitch = nose down) or brake
  (backwards), through a lightly damped second-order loop, so the camera pitches with an
  overshoot and a pitch-rate spike on every speed change and comes back upright when the speed
  is steady;
- a small random roll wobble and wheel slip noise on speed and yaw rate.
Seeded: the same seed and the same reference sequence give the same trajectory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.geometry import make_transform, rotation_from_ypr
from sim.robot import RobotParams

GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class RobotState:
    """Ground truth of the robot in the world frame (x, y in m; yaw, pitch, roll in rad)."""

    time_s: float
    x: float
    y: float
    yaw: float
    speed_mps: float
    yaw_rate_rps: float
    accel_mps2: float
    pitch_rad: float
    pitch_rate_rps: float
    roll_rad: float
    roll_rate_rps: float


class Sk8oDynamics:
    """Integrates the closed-loop model; ``step`` once per command period."""

    def __init__(self, params: RobotParams | None = None,
                 start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0), seed: int = 0) -> None:
        self.params = params or RobotParams()
        self._rng = np.random.default_rng([int(seed), 0xD1A])
        self._t = 0.0
        self._x, self._y, self._yaw = (float(v) for v in start_pose)
        self._v = 0.0
        self._w = 0.0
        self._a = 0.0
        self._pitch = 0.0
        self._pitch_rate = 0.0
        self._roll = 0.0
        self._roll_rate = 0.0
        self._T_body_camera = self.params.T_body_camera()

    @property
    def state(self) -> RobotState:
        return RobotState(*(float(v) for v in (
            self._t, self._x, self._y, self._yaw, self._v, self._w, self._a,
            self._pitch, self._pitch_rate, self._roll, self._roll_rate)))

    def step(self, speed_ref_mps: float, yaw_rate_ref_rps: float, dt_s: float) -> RobotState:
        """Advance by ``dt_s`` with the references held constant; returns the new state."""
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be positive, got {dt_s}")
        p = self.params
        v_ref = float(np.clip(speed_ref_mps, -p.max_speed_mps, p.max_speed_mps))
        w_ref = float(np.clip(yaw_rate_ref_rps, -p.max_yaw_rate_rps, p.max_yaw_rate_rps))
        n = max(1, int(math.ceil(dt_s / p.substep_s - 1e-9)))
        h = dt_s / n
        wn = 2.0 * math.pi * p.pitch_natural_hz
        zeta = p.pitch_damping_ratio
        roll_sigma = math.radians(p.roll_noise_deg)
        noise = self._rng.standard_normal((n, 3))
        # Slip: the wheels' speed error is correlated over a step, not white per substep.
        slip = 1.0 + p.slip_noise_fraction * noise[0, 0]
        w_noise = p.yaw_rate_noise_rps * noise[0, 1]
        for k in range(n):
            self._a = (v_ref - self._v) / p.speed_tau_s
            self._v += self._a * h
            self._w += (w_ref - self._w) / p.yaw_rate_tau_s * h
            lean = p.pitch_gain * math.atan(self._a / GRAVITY_MPS2)
            pitch_acc = wn * wn * (lean - self._pitch) - 2.0 * zeta * wn * self._pitch_rate
            self._pitch_rate += pitch_acc * h
            self._pitch += self._pitch_rate * h
            # Roll: an Ornstein-Uhlenbeck wobble around the lean a turn needs.
            roll_ref = math.atan(self._v * self._w / GRAVITY_MPS2) * 0.2
            droll = (roll_ref - self._roll) / p.roll_tau_s * h + roll_sigma * math.sqrt(
                2.0 * h / p.roll_tau_s) * noise[k, 2]
            self._roll += droll
            self._roll_rate = droll / h
            v_true = self._v * slip
            yaw_mid = self._yaw + 0.5 * (self._w + w_noise) * h
            self._x += v_true * math.cos(yaw_mid) * h
            self._y += v_true * math.sin(yaw_mid) * h
            self._yaw = math.atan2(math.sin(self._yaw + (self._w + w_noise) * h),
                                   math.cos(self._yaw + (self._w + w_noise) * h))
            self._t += h
        return self.state

    def T_world_body(self) -> np.ndarray:
        """Body frame (origin at the wheel axle, x forward, z up) -> world, with pitch and roll."""
        R = rotation_from_ypr(self._yaw, self._pitch, self._roll)
        return make_transform(R, (self._x, self._y, self.params.axle_height_m))

    def T_world_camera(self) -> np.ndarray:
        """Optical camera frame -> world, including the body's pitch and roll."""
        return self.T_world_body() @ self._T_body_camera

    def angular_velocity_camera_rps(self) -> np.ndarray:
        """Camera angular velocity in the optical frame (small-angle body rates), for blur."""
        omega_body = np.array([self._roll_rate, self._pitch_rate, self._w])
        return self._T_body_camera[:3, :3].T @ omega_body

    def block(self, x: float, y: float) -> None:
        """An obstacle stops the robot: put it back at (x, y) with no forward speed.

        The balancing loop sees the sudden stop as a hard brake, so the body pitches back.
        """
        self._x, self._y = float(x), float(y)
        self._pitch_rate -= self._v / max(self.params.speed_tau_s, 1e-3) * 0.05
        self._v = 0.0
        self._a = 0.0

    def reset(self, pose: tuple[float, float, float]) -> None:
        """Put the robot at rest, upright, at ``pose`` (x, y, yaw); keeps the noise stream."""
        self._x, self._y, self._yaw = (float(v) for v in pose)
        self._v = self._w = self._a = 0.0
        self._pitch = self._pitch_rate = self._roll = self._roll_rate = 0.0
