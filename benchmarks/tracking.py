"""Path tracking: the thesis' carrot law and regulated pure pursuit on the thesis' three drives.

Closed loop at 15 Hz: the follower reads the simulator's ground-truth pose, its command goes
through SK8O's balanced dynamics (speed and yaw-rate lags, wheel slip, yaw noise). Cross-track
error is the distance from the robot to the reference path at every step. Several seeds, the
worst max and the mean RMS are reported. Limits are the thesis' 0.25 m/s and 30 deg/s.

Run: python3 benchmarks/tracking.py
"""

from __future__ import annotations

import math

import numpy as np

from sim.dynamics import Sk8oDynamics
from sim.profiles import PROFILES
from skills.control import CarrotFollower, FollowerParams, Polyline

DT_S = 1.0 / 15.0
SEEDS = (0, 1, 2)
DRIVES = (("straight_5m", "straight", 0.03), ("l_4m_3m", "L", 0.08), ("circle_2m", "circle", 0.04))
THESIS_REAL_ROBOT_M = {"straight": 0.10, "L": 0.17, "circle": 0.13}


def drive(law: str, path: np.ndarray, seed: int, max_s: float = 180.0) -> dict:
    follower = CarrotFollower(FollowerParams(law=law))
    dynamics = Sk8oDynamics(start_pose=(0.0, 0.0, 0.0), seed=seed)
    state = dynamics.state
    line = Polyline(path)
    errors = []
    done = False
    for _ in range(int(max_s / DT_S)):
        cmd = follower.update((state.x, state.y, state.yaw), path, DT_S)
        if cmd.done:
            done = True
            break
        state = dynamics.step(cmd.speed_mps, cmd.yaw_rate_rps, DT_S)
        errors.append(abs(line.project(np.array([state.x, state.y])).cross_track_m))
    e = np.array(errors)
    return {"max_m": float(e.max()), "rms_m": float(math.sqrt(np.mean(e**2))),
            "time_s": len(errors) * DT_S, "done": done,  # one error per simulated step
            "goal_m": float(np.hypot(state.x - path[-1, 0], state.y - path[-1, 1]))}


def main() -> None:
    print(f"{'drive':>9} {'law':>7} {'max cm':>7} {'rms cm':>7} {'goal':>6} {'time s':>7} "
          f"{'stop cm':>8} {'done':>5} {'real robot (thesis)':>20}")
    worst = {}
    for profile_name, label, goal_m in DRIVES:
        path = PROFILES[profile_name].path_xy
        for law in ("thesis", "rpp"):
            runs = [drive(law, path, seed) for seed in SEEDS]
            max_m = max(r["max_m"] for r in runs)
            rms_m = float(np.mean([r["rms_m"] for r in runs]))
            worst[(label, law)] = max_m
            print(f"{label:>9} {law:>7} {max_m * 100:7.1f} {rms_m * 100:7.2f} {goal_m * 100:6.0f} "
                  f"{np.mean([r['time_s'] for r in runs]):7.1f} "
                  f"{max(r['goal_m'] for r in runs) * 100:8.1f} "
                  f"{str(all(r['done'] for r in runs)):>5} "
                  f"{THESIS_REAL_ROBOT_M[label] * 100:17.0f} cm")
    parts = [f"{label} {worst[(label, 'thesis')] * 100:.1f}/{worst[(label, 'rpp')] * 100:.1f} cm "
             f"(goal <= {goal_m * 100:.0f})" for _, label, goal_m in DRIVES]
    print("tracking max cross-track thesis/rpp: " + " | ".join(parts))


if __name__ == "__main__":
    main()
