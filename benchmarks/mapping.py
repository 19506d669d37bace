"""Mapping chain timings per 640x480 frame: stages at stride 1 and 2, inflation on 200x200, and a
per-point Python version of the same update (the thesis' structure) measured on a subset, scaled.

Run: python3 benchmarks/mapping.py
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

from common.camera import D455_640x480
from common.geometry import R_BODY_OPTICAL, invert_transform, make_transform, rotation_from_ypr
from common.gridmap import OCCUPIED, classify
from perception.depth_filter import remove_speckles
from perception.mapping import Mapper, MapperConfig
from perception.mapping.raycast import cast_free_reference
from sim.render import Renderer
from sim.world import load_world
from skills.planning.costmap import CostmapConfig, build_costmap

REPEATS = 30
SUBSET_PIXELS = 20_000


def lab_frames(count: int = 8):
    world = load_world("lab")
    renderer = Renderer(world, D455_640x480, seed=1)
    T_map_world = invert_transform(world.T_world_map())
    out = []
    for k in range(count):
        x, y, yaw = 1.0 + 0.4 * k, 3.0 - 0.1 * k, 0.15 * math.sin(k)
        R = rotation_from_ypr(yaw, math.radians(10.0), 0.0) @ R_BODY_OPTICAL
        T_world_camera = make_transform(R, (x, y, 0.45))
        out.append((renderer.render(T_world_camera, stamp_ns=k), T_map_world @ T_world_camera))
    return out


def time_mapper(frames, stride: int) -> dict[str, float]:
    mapper = Mapper(MapperConfig(stride=stride))
    samples: dict[str, list[float]] = {}
    for _ in range(3):  # warm-up: ray table, grid growth
        mapper.integrate(*frames[0])
    for i in range(REPEATS):
        frame, T = frames[i % len(frames)]
        for key, value in mapper.integrate(frame, T).items():
            samples.setdefault(key, []).append(value)
    return {key: statistics.median(values) for key, values in samples.items()}


def python_reference_ms(frame, T_map_camera) -> tuple[float, float]:
    """Per-pixel loop (back-project, transform, band, bin) on a subset scaled to the frame, plus
    one Bresenham line per seen cell in Python, as the thesis did it."""
    intr = frame.intrinsics
    depth = frame.depth_mm
    R = T_map_camera[:3, :3].tolist()
    t = T_map_camera[:3, 3].tolist()
    cell, origin = 0.1, -10.0
    counts = np.zeros((200, 200), np.int32)
    seen = set()
    rng = np.random.default_rng(0)
    pixels = rng.choice(intr.width * intr.height, SUBSET_PIXELS, replace=False).tolist()
    start = time.perf_counter()
    for p in pixels:
        v, u = divmod(p, intr.width)
        d = int(depth[v, u])
        if d == 0 or d > 5000:
            continue
        z = d * 0.001
        x = (u - intr.cx) / intr.fx * z
        y = (v - intr.cy) / intr.fy * z
        mx = R[0][0] * x + R[0][1] * y + R[0][2] * z + t[0]
        my = R[1][0] * x + R[1][1] * y + R[1][2] * z + t[1]
        mz = R[2][0] * x + R[2][1] * y + R[2][2] * z + t[2]
        if mz < -0.15 or mz > 1.0:
            continue
        row, col = int(math.floor((my - origin) / cell)), int(math.floor((mx - origin) / cell))
        if 0 <= row < 200 and 0 <= col < 200:
            if mz >= 0.05 and d <= 3500:
                counts[row, col] += 1
            seen.add(row * 200 + col)
    pixel_ms = (time.perf_counter() - start) * 1e3 * (intr.width * intr.height) / SUBSET_PIXELS
    stop = counts >= 4
    origin_rc = ((t[1] - origin) / cell, (t[0] - origin) / cell)
    start = time.perf_counter()
    cast_free_reference(stop, np.array(sorted(seen)), origin_rc)
    ray_ms = (time.perf_counter() - start) * 1e3
    return pixel_ms, ray_ms


def time_call(fn, repeats: int = 200) -> float:
    fn()
    values = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        values.append((time.perf_counter() - start) * 1e3)
    return statistics.median(values)


def main() -> None:
    frames = lab_frames()
    results = {stride: time_mapper(frames, stride) for stride in (1, 2)}
    stages = ["project_ms", "bin_ms", "update_ms", "total_ms"]
    print("Mapping chain per 640x480 lab frame (median of %d frames, log-odds grid, 10 cm cells)" % REPEATS)
    print(f"{'stage':<14}" + "".join(f"{'stride ' + str(s):>12}" for s in results))
    for stage in stages:
        print(f"{stage:<14}" + "".join(f"{results[s][stage]:>12.2f}" for s in results))

    speckle = {s: time_call(lambda s=s: remove_speckles(np.ascontiguousarray(frames[0][0].depth_mm[::s, ::s]),
                                                          max(1, 40 // (s * s))), 30) for s in (1, 2)}
    print(f"{'speckle (opt)':<14}" + "".join(f"{speckle[s]:>12.2f}" for s in (1, 2)))

    pixel_ms, ray_ms = python_reference_ms(*frames[0])
    python_ms = pixel_ms + ray_ms
    ratio = python_ms / results[1]["total_ms"]
    print(f"\nPer-point Python, same update at stride 1 ({SUBSET_PIXELS} pixels timed, scaled to 307200):")
    print(f"  pixels {pixel_ms:.0f} ms + Bresenham rays {ray_ms:.0f} ms = {python_ms:.0f} ms "
          f"-> vectorised is {ratio:.0f}x faster")

    mapper = Mapper(MapperConfig())
    for frame, T in frames:
        mapper.integrate(frame, T)
    # The inflation the robot drives by is the planner's costmap (skills/planning/costmap.py).
    log_odds, geometry = mapper.log_odds()[:200, :200], mapper.geometry
    geometry = type(geometry)(geometry.cell_size_m, 200, 200, geometry.origin_x_m, geometry.origin_y_m)
    occupied = classify(log_odds) == OCCUPIED
    block_ms = time_call(lambda: build_costmap(log_odds, geometry, CostmapConfig(inflation_cells=2)))
    radius_ms = time_call(lambda: build_costmap(log_odds, geometry, CostmapConfig()))
    print(f"\nCostmap (inflation + inferred walls + shadows) on 200x200 ({int(occupied.sum())} occupied cells): "
          f"block 5x5 {block_ms:.3f} ms, footprint radius {radius_ms:.3f} ms")
    print(f"mapping stride1 {results[1]['total_ms']:.1f} ms (goal <= 8) | stride2 {results[2]['total_ms']:.1f} ms "
          f"(goal <= 3) | inflation {max(block_ms, radius_ms):.2f} ms (goal <= 1) | {ratio:.0f}x python loop")


if __name__ == "__main__":
    main()
