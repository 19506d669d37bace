"""Yaw, pitch and roll rates from successive poses (thesis section 5.1).

The robot postpones mapping and planning while a rate exceeds its limit, because motion blur
smears point clouds and loses tracking. Angles come from the body orientation in the
floor-aligned map frame, so yaw is the heading and pitch is the balancing lean.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.geometry import R_BODY_OPTICAL, wrap_angle, ypr_from_rotation


@dataclass(frozen=True)
class AngularRates:
    yaw_rate_rps: float
    pitch_rate_rps: float
    roll_rate_rps: float

    def exceeds(self, yaw_limit_rps: float, pitch_limit_rps: float, roll_limit_rps: float) -> bool:
        return (abs(self.yaw_rate_rps) > yaw_limit_rps or abs(self.pitch_rate_rps) > pitch_limit_rps
                or abs(self.roll_rate_rps) > roll_limit_rps)


ZERO_RATES = AngularRates(0.0, 0.0, 0.0)


class RateEstimator:
    """Differences the thesis' Euler angles of successive camera poses over their stamps."""

    def __init__(self, min_dt_s: float = 1e-4) -> None:
        self.min_dt_s = min_dt_s
        self._last: tuple[float, tuple[float, float, float]] | None = None

    def reset(self) -> None:
        """Forget the previous pose (after a loss the next pose starts a new difference)."""
        self._last = None

    def update(self, stamp_s: float, T_map_camera: np.ndarray) -> AngularRates:
        """Rates between the previous pose and this one; zero for the first pose after a reset."""
        R_map_body = T_map_camera[:3, :3] @ R_BODY_OPTICAL.T
        ypr = ypr_from_rotation(R_map_body)
        last, self._last = self._last, (stamp_s, ypr)
        if last is None:
            return ZERO_RATES
        dt = stamp_s - last[0]
        if dt < self.min_dt_s:
            return ZERO_RATES
        d = [float(wrap_angle(a - b)) / dt for a, b in zip(ypr, last[1], strict=True)]
        return AngularRates(d[0], d[1], d[2])
