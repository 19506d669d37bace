"""SK8O's motion limits, defined once: every layer that clips, checks or plans with them imports these.

The thesis' robot: forward speed at most 0.25 m/s (velocity reference 8) and yaw rate at most
30 deg/s (yaw-rate reference 1.0; SLAM loses tracking on faster turns).
"""

from __future__ import annotations

import math

MAX_SPEED_MPS = 0.25
MAX_YAW_RATE_DPS = 30.0
MAX_YAW_RATE_RPS = math.radians(MAX_YAW_RATE_DPS)
