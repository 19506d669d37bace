"""The LCM motor link as SK8O's motor controller defines it: channel names and reference units.

Both sides of the link read this: the bridge (robot/bridge.py, whose config may override the
channels and scale) and the simulator's motor-board stand-in (sim/motor_board.py).
"""

from __future__ import annotations

import math
import socket

DEFAULT_LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
"""UDP multicast, ttl=0: the datagrams never leave the machine."""


def private_lcm_url() -> str:
    """DEFAULT_LCM_URL's group on a UDP port no socket here holds now, for a link of its own (a simulated
    run, a test). A random port could be one another socket holds without address reuse, and then LCM
    cannot bind it."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("", 0))
        port = probe.getsockname()[1]
    return f"udpm://239.255.76.67:{port}?ttl=0"
MOTION_REF_CHANNEL = "SK8O_MOTION_REF"
JOYSTICK_CHANNEL = "SK8O_JOYSTICK"
ROBOT_STATE_CHANNEL = "SK8O_ROBOT_STATE"

# The controller's units (motion_ref_t.lcm): velocity_ref 8 = 0.25 m/s forward, yaw_rate_ref 1.0 =
# 30 deg/s counter-clockwise.
MPS_PER_VELOCITY_REF = 0.25 / 8.0
RPS_PER_YAW_RATE_REF = math.radians(30.0)
