"""Stall detection: the robot was told to move and did not.

Commanded forward motion that neither the wheels (measured speed from the motor board) nor the camera
(SLAM displacement) confirms for ``window_s`` means the robot is pushing against something it did not
map - glass, a thin rail, a step below the height band. The executive stops, marks the cells in front
as occupied and fails the drive with "stalled", so recovery can run.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple


@dataclass(frozen=True)
class StallParams:
    window_s: float = 1.0  # disagreement this long is a stall (longer than the speed lag, 0.35 s)
    min_command_mps: float = 0.05  # slower commands are not checked
    motion_fraction: float = 0.25  # measured / visual motion below this share of the commanded is none


class _Sample(NamedTuple):  # one per control tick: a tuple costs less to make than a frozen dataclass
    t_s: float
    commanded_mps: float
    measured_mps: float | None
    xy: tuple[float, float] | None


class StallDetector:
    """Feed it every control tick; it returns the reason once the robot is stalled."""

    def __init__(self, params: StallParams | None = None) -> None:
        self.params = params or StallParams()
        self._samples: deque[_Sample] = deque()

    def reset(self) -> None:
        self._samples.clear()

    def update(self, t_s: float, commanded_mps: float, measured_mps: float | None,
               xy: tuple[float, float] | None) -> str | None:
        """``commanded_mps``: the command in force since the last tick; None sources are not used."""
        p = self.params
        if commanded_mps < p.min_command_mps:
            self._samples.clear()
            return None
        self._samples.append(_Sample(t_s, commanded_mps, measured_mps, xy))
        while self._samples and t_s - self._samples[0].t_s > p.window_s:
            self._samples.popleft()
        window = list(self._samples)
        if len(window) < 2 or window[-1].t_s - window[0].t_s < p.window_s - 1e-6:
            return None
        commanded = sum(s.commanded_mps for s in window) / len(window)
        if all(s.measured_mps is not None for s in window):
            measured = sum(abs(s.measured_mps) for s in window if s.measured_mps is not None) / len(window)
            if measured < p.motion_fraction * commanded:
                return (f"stalled: commanded {commanded:.2f} m/s for {p.window_s:.1f} s, wheels measured "
                        f"{measured:.2f} m/s")
        first, last = window[0].xy, window[-1].xy
        if first is not None and last is not None:
            moved = math.hypot(last[0] - first[0], last[1] - first[1])
            expected = commanded * (window[-1].t_s - window[0].t_s)
            if moved < p.motion_fraction * expected:
                return (f"stalled: commanded {commanded:.2f} m/s for {p.window_s:.1f} s, the camera moved "
                        f"{moved * 100:.0f} cm")
        return None


__all__ = ["StallDetector", "StallParams"]
