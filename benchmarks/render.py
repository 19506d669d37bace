"""Simulator speed: ms per RGB-D frame at 640x480 (lab, hall) and lockstep speed at 320x240.

Goals (issue 3): at most 25 ms per 640x480 frame on one core, so the simulator keeps 15 Hz with
room for SLAM; the lockstep simulator (dynamics + collisions + render at 15 Hz) at least 5x
faster than real time at 320x240. OpenCV is held to one thread and the renderer computes depth on
the calling thread (``threads=1``), so the figures are per core.

Run: python3 benchmarks/render.py [--frames N]
"""

from __future__ import annotations

import argparse
import math
import time

import cv2
import numpy as np

from common.camera import D455_640x480
from sim.dynamics import Sk8oDynamics
from sim.node import SimCore
from sim.profiles import l_4m_3m
from sim.render import Renderer
from sim.robot import RobotParams
from sim.world import load_world

GOAL_FRAME_MS = 25.0
GOAL_LOCKSTEP_X = 5.0


def drive_poses(world, n: int) -> list[tuple[np.ndarray, float]]:
    """Camera poses and angular rates along a drive: a turn on the spot, then forward."""
    dyn = Sk8oDynamics(RobotParams(), world.start_pose, seed=0)
    out = []
    for k in range(n):
        speed, yaw_rate = (0.0, math.radians(30.0)) if k < n // 2 else (0.25, 0.0)
        dyn.step(speed, yaw_rate, 1.0 / 15.0)
        out.append((dyn.T_world_camera(), float(np.linalg.norm(dyn.angular_velocity_camera_rps()))))
    return out


def time_renders(world_name: str, frames: int) -> dict:
    world = load_world(world_name)
    renderer = Renderer(world, D455_640x480, seed=0, threads=1)
    poses = drive_poses(world, frames)
    renderer.render(poses[0][0])  # first call builds nothing new, but warms caches
    times, valid, features = [], [], []
    orb = cv2.ORB_create(nfeatures=2000)
    for k, (T, rate) in enumerate(poses):
        t0 = time.perf_counter()
        frame = renderer.render(T, angular_rate_rps=rate, stamp_ns=k)
        times.append(time.perf_counter() - t0)
        valid.append(float((frame.depth_mm > 0).mean()))
        if k % 10 == 0:
            features.append(len(orb.detect(cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY), None)))
    ms = np.array(times) * 1000.0
    return {"world": world_name, "median_ms": float(np.median(ms)), "min_ms": float(ms.min()),
            "p90_ms": float(np.percentile(ms, 90)),
            "max_ms": float(ms.max()), "valid": float(np.mean(valid)), "orb": float(np.mean(features))}


def lockstep_speed(world_name: str, seconds_sim: float) -> dict:
    world = load_world(world_name)
    core = SimCore(world, intrinsics=D455_640x480.scaled(320, 240), seed=0)
    dt = 1.0 / 15.0
    steps = int(round(seconds_sim / dt))
    t0 = time.perf_counter()
    for k in range(steps):
        core.step(l_4m_3m.reference_at(k * dt), dt)
    wall = time.perf_counter() - t0
    return {"world": world_name, "steps": steps, "sim_s": steps * dt, "wall_s": wall,
            "x_real_time": steps * dt / wall, "ms_per_step": wall / steps * 1000.0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120, help="frames per world (default 120)")
    parser.add_argument("--sim-seconds", type=float, default=30.0, help="lockstep run length")
    args = parser.parse_args()
    cv2.setNumThreads(1)

    rows = [time_renders(name, args.frames) for name in ("lab", "hall", "cluttered")]
    print(f"{'world':<10} {'median ms':>10} {'min ms':>7} {'p90 ms':>8} {'max ms':>8} {'valid depth':>12} {'ORB':>6}"
          "   (640x480)")
    for r in rows:
        print(f"{r['world']:<10} {r['median_ms']:>10.1f} {r['min_ms']:>7.1f} {r['p90_ms']:>8.1f} {r['max_ms']:>8.1f} "
              f"{r['valid']:>11.0%} {r['orb']:>6.0f}")
    print()
    lock = [lockstep_speed(name, args.sim_seconds) for name in ("lab", "hall")]
    print(f"{'world':<10} {'steps':>6} {'sim s':>7} {'wall s':>7} {'ms/step':>8} {'x real time':>12}"
          "   (320x240 lockstep)")
    for r in lock:
        print(f"{r['world']:<10} {r['steps']:>6} {r['sim_s']:>7.1f} {r['wall_s']:>7.2f} {r['ms_per_step']:>8.1f} "
              f"{r['x_real_time']:>12.1f}")
    by = {r["world"]: r for r in rows}
    slowest = min(lock, key=lambda r: r["x_real_time"])
    print(f"render 640x480 lab {by['lab']['median_ms']:.1f} ms (goal <= {GOAL_FRAME_MS:.0f}) | "
          f"hall {by['hall']['median_ms']:.1f} ms (goal <= {GOAL_FRAME_MS:.0f}) | "
          f"lockstep 320x240 {slowest['x_real_time']:.1f}x real time "
          f"({slowest['world']}, goal >= {GOAL_LOCKSTEP_X:.0f}x)")


if __name__ == "__main__":
    main()
