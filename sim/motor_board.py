"""The simulator's stand-in for SK8O's motor controller, on the real LCM link.

In the robot's own topology (`sk8o sim --processes`) nothing upstream knows it is simulated: the
bridge sends `motion_ref_t` over LCM (UDP multicast, ttl=0) in the controller's units, and this board
receives it, hands the references in SI to the dynamics, and sends `robot_state_t` back after each
step, as the real controller does. Like a real controller it holds still when the references stop
coming (``timeout_s``), whatever the last one said.
"""

from __future__ import annotations

import logging
import math
import threading
import time

from bus_schemas.lcm_gen.sk8o_lcm import motion_ref_t, robot_state_t
from bus_schemas.lcm_link import (
    DEFAULT_LCM_URL,
    MOTION_REF_CHANNEL,
    MPS_PER_VELOCITY_REF,
    ROBOT_STATE_CHANNEL,
    RPS_PER_YAW_RATE_REF,
)

log = logging.getLogger("sk8o.sim.motor_board")

BOARD_TIMEOUT_S = 0.2
"""References older than this are not obeyed: the board stops (three bridge periods at 15 Hz)."""


class MotorBoardError(RuntimeError):
    """The LCM link cannot be opened (bad URL, no multicast route)."""


class LcmMotorBoard:
    """Receives motion references and sends controller state over LCM; thread-safe."""

    def __init__(self, lcm_url: str = DEFAULT_LCM_URL, motion_ref_channel: str = MOTION_REF_CHANNEL,
                 robot_state_channel: str = ROBOT_STATE_CHANNEL, timeout_s: float = BOARD_TIMEOUT_S,
                 battery_v: float = 25.2) -> None:
        import lcm

        try:
            self.lc = lcm.LCM(lcm_url)
        except (RuntimeError, OSError) as exc:
            raise MotorBoardError(f"cannot open LCM at '{lcm_url}': {exc} (UDP multicast on loopback needs a "
                                  "route: ip route add 239.0.0.0/8 dev lo)") from exc
        self.robot_state_channel = robot_state_channel
        self.timeout_s = timeout_s
        self.battery_v = battery_v
        self.received = 0
        self.malformed = 0
        self.stale = 0  # steps that found no fresh reference and held still
        self._lock = threading.Lock()
        self._ref: tuple[float, float, float] | None = None  # velocity_ref, yaw_rate_ref, monotonic arrival
        self._stop = threading.Event()
        self.lc.subscribe(motion_ref_channel, self._on_motion_ref)
        self._thread = threading.Thread(target=self._loop, name="motor-board:lcm", daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self.lc.handle_timeout(50)
            except Exception as exc:  # noqa: BLE001 - a bad datagram must not stop the board
                log.warning("LCM receive error: %s", exc)

    def _on_motion_ref(self, channel: str, data: bytes) -> None:
        try:
            ref = motion_ref_t.decode(data)
        except ValueError:
            self.malformed += 1
            return
        v, w = float(ref.velocity_ref), float(ref.yaw_rate_ref)
        if not (math.isfinite(v) and math.isfinite(w)):
            self.malformed += 1
            return
        with self._lock:
            self._ref = (v, w, time.monotonic())
            self.received += 1

    def command(self) -> tuple[float, float]:
        """(speed_mps, yaw_rate_rps) to drive now: the newest fresh reference, else zero."""
        with self._lock:
            ref = self._ref
        if ref is None or time.monotonic() - ref[2] > self.timeout_s:
            self.stale += ref is not None
            return 0.0, 0.0
        return ref[0] * MPS_PER_VELOCITY_REF, ref[1] * RPS_PER_YAW_RATE_REF

    def send_state(self, stamp_ns: int, measured_speed_mps: float, measured_yaw_rate_rps: float) -> None:
        """`robot_state_t` after a step: balancing, with the wheels' measured motion in robot units."""
        st = robot_state_t()
        st.utime = int(stamp_ns) // 1000
        st.battery_v = self.battery_v
        st.balancing = True
        st.balance_mode = "balancing"
        st.velocity_measured = measured_speed_mps / MPS_PER_VELOCITY_REF
        st.yaw_rate_measured = measured_yaw_rate_rps / RPS_PER_YAW_RATE_REF
        st.odometry_valid = True
        self.lc.publish(self.robot_state_channel, st.encode())

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
