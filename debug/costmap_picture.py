"""The navigation rules at one instant of a recording, as a picture (docs/navigation.md).

From the newest grid at time T, the robot's pose and the path it followed, the picture shows what the
planner and the follower saw: cells seen free, unknown and occupied; the inflation the footprint's centre
may not enter; walls inferred across unseen gaps; the unseen shadows of obstacles; the path; how far along
it the footprint stays on seen-free cells (the free distance) and the cell that ends it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from common.gridmap import FREE, OCCUPIED, msg_to_grid
from debug.scan import scan
from skills.control.free_space import free_ahead
from skills.control.path import Polyline
from skills.planning.costmap import Costmap, CostmapConfig, build_costmap

TOPICS = ("map/grid", "plan/path", "slam/pose", "sim/truth", "executive/tree")

# BGR colours.
COLOURS = {
    "seen free": (250, 250, 250),
    "unknown": (195, 195, 195),
    "occupied": (30, 30, 30),
    "inflation (centre may not enter)": (200, 185, 240),
    "inferred wall": (40, 40, 150),
    "unseen shadow (avoided)": (120, 190, 250),
    "marked after a stall": (0, 0, 200),
}
PATH_BGR = (170, 0, 170)
FREE_RUN_BGR = (40, 170, 40)
STOP_BGR = (0, 0, 230)
ROBOT_BGR = (200, 90, 20)
TEXT_BGR = (20, 20, 20)


class NoCostmapError(ValueError):
    """The recording has no grid or no pose at the asked time."""


@dataclass
class CostmapPicture:
    path: Path
    t_s: float
    free_distance_m: float | None
    stop_reason: str


def _latest(messages, topic: str, until_ns: int):
    chosen = None
    for r in messages:
        if r.topic == topic:
            if r.log_time_ns > until_ns:
                break
            chosen = r
    return chosen


def _marks(messages, until_ns: int) -> np.ndarray:
    import json

    marks: list = []
    for r in messages:
        if r.topic != "executive/tree" or r.log_time_ns > until_ns:
            continue
        for change in r.decode().blackboard_changes:
            if change.key == "marked_obstacles":
                marks = json.loads(change.value) or []
    return np.asarray(marks, dtype=float).reshape(-1, 2)


def _pose(messages, until_ns: int) -> tuple[float, float, float] | None:
    truth = _latest(messages, "sim/truth", until_ns)
    if truth is not None:
        p = truth.decode().robot_map
        return p.x_m, p.y_m, p.yaw_rad
    slam = _latest(messages, "slam/pose", until_ns)
    if slam is not None:
        p = slam.decode().robot
        return p.x_m, p.y_m, p.yaw_rad
    return None


def _layers_image(costmap: Costmap, rows: slice, cols: slice, px: int) -> np.ndarray:
    cls = costmap.classes[rows, cols]
    img: np.ndarray = np.empty(cls.shape + (3,), dtype=np.uint8)  # numpy's stubs get this shape wrong
    img[:] = COLOURS["unknown"]
    img[cls == FREE] = COLOURS["seen free"]
    img[costmap.shadow[rows, cols]] = COLOURS["unseen shadow (avoided)"]
    inflation = costmap.blocked[rows, cols] & (cls != OCCUPIED) & ~costmap.inferred[rows, cols]
    img[inflation] = COLOURS["inflation (centre may not enter)"]
    img[costmap.inferred[rows, cols]] = COLOURS["inferred wall"]
    img[cls == OCCUPIED] = COLOURS["occupied"]
    img = img[::-1]  # map y up
    return cv2.resize(img, (img.shape[1] * px, img.shape[0] * px), interpolation=cv2.INTER_NEAREST)


def draw_costmap_at(recording: Path, t_s: float, out: Path, window_m: float = 6.0,
                    px_per_cell: int = 8, config: CostmapConfig | None = None) -> CostmapPicture:
    """Write the picture of the costmap around the robot at ``t_s`` seconds into the recording."""
    rec = scan(recording, keep=TOPICS, until_s=t_s + 0.01)
    messages = rec.messages
    if not messages:
        raise NoCostmapError(f"{recording}: no grid, pose, path or tree messages")
    t0 = rec.start_ns
    until = t0 + int(t_s * 1e9)
    if rec.end_ns < until:  # the scan stops at the first message after t: none came, the file ended
        raise NoCostmapError(f"{recording}: the recording ends at t = {rec.duration_s:.1f} s, before {t_s:.1f} s")
    grid_rec = _latest(messages, "map/grid", until)
    pose = _pose(messages, until)
    if grid_rec is None or pose is None:
        raise NoCostmapError(f"{recording}: no grid and pose at or before t = {t_s:.1f} s")
    log_odds, geometry = msg_to_grid(grid_rec.decode())
    marks = _marks(messages, until)
    costmap = build_costmap(log_odds, geometry, config, marks)
    path_rec = _latest(messages, "plan/path", until)
    path_xy = None
    if path_rec is not None:
        p = path_rec.decode()
        if p.ok and len(p.points) >= 2:
            path_xy = np.array([(q.x, q.y) for q in p.points], dtype=float)

    c = geometry.cell_size_m
    half = window_m / 2
    r0, c0 = geometry.cell_of(pose[0] - half, pose[1] - half)
    r1, c1 = geometry.cell_of(pose[0] + half, pose[1] + half)
    rows = slice(max(int(r0), 0), min(int(r1) + 1, geometry.height))
    cols = slice(max(int(c0), 0), min(int(c1) + 1, geometry.width))
    img = _layers_image(costmap, rows, cols, px_per_cell)
    height = img.shape[0]
    x_left = geometry.origin_x_m + cols.start * c
    y_bottom = geometry.origin_y_m + rows.start * c
    scale = px_per_cell / c

    def to_px(xy) -> np.ndarray:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        px = np.stack([(xy[:, 0] - x_left) * scale, height - (xy[:, 1] - y_bottom) * scale], axis=1)
        return px.round().astype(np.int32)

    for mark in marks:
        cv2.drawMarker(img, tuple(to_px(mark)[0]), COLOURS["marked after a stall"], cv2.MARKER_TILTED_CROSS, 10, 2)
    free = None
    if path_xy is not None:
        cv2.polylines(img, [to_px(path_xy)], False, PATH_BGR, 2, cv2.LINE_AA)
        line = Polyline(path_xy)
        s_m = line.project(np.array(pose[:2])).s_m
        free = free_ahead(costmap, line, s_m, (pose[0], pose[1]))
        run = np.array([line.point_at(s) for s in np.linspace(s_m, s_m + free.distance_m, 30)])
        cv2.polylines(img, [to_px(run)], False, FREE_RUN_BGR, 5, cv2.LINE_AA)
        if free.blocked_xy is not None:
            cv2.drawMarker(img, tuple(to_px(free.blocked_xy)[0]), STOP_BGR, cv2.MARKER_TILTED_CROSS, 18, 3)
    radius_px = int(round(costmap.config.robot_radius_m * scale))
    centre = tuple(to_px(pose[:2])[0])
    cv2.circle(img, centre, radius_px, ROBOT_BGR, 2, cv2.LINE_AA)
    tip = to_px((pose[0] + 0.35 * math.cos(pose[2]), pose[1] + 0.35 * math.sin(pose[2])))[0]
    cv2.arrowedLine(img, centre, tuple(tip), ROBOT_BGR, 2, cv2.LINE_AA, tipLength=0.3)
    img = _with_legend(img, t_s, free, scale)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), img):
        raise OSError(f"could not write {out}")
    return CostmapPicture(out, t_s, None if free is None else free.distance_m, "" if free is None else free.reason)


def _with_legend(img: np.ndarray, t_s: float, free, px_per_m: float) -> np.ndarray:
    legend_w = 330
    canvas = np.full((max(img.shape[0], 330), img.shape[1] + legend_w, 3), 255, dtype=np.uint8)
    canvas[:img.shape[0], :img.shape[1]] = img
    x = img.shape[1] + 12
    font = cv2.FONT_HERSHEY_SIMPLEX
    y = 24
    cv2.putText(canvas, f"t = {t_s:.1f} s", (x, y), font, 0.6, TEXT_BGR, 1, cv2.LINE_AA)
    y += 26
    for name, colour in COLOURS.items():
        cv2.rectangle(canvas, (x, y - 12), (x + 18, y + 4), colour, -1)
        cv2.rectangle(canvas, (x, y - 12), (x + 18, y + 4), (90, 90, 90), 1)
        cv2.putText(canvas, name, (x + 26, y), font, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
        y += 24
    for name, colour, width in (("planned path", PATH_BGR, 2), ("free distance ahead", FREE_RUN_BGR, 5),
                                ("footprint and heading", ROBOT_BGR, 2)):
        cv2.line(canvas, (x, y - 4), (x + 18, y - 4), colour, width)
        cv2.putText(canvas, name, (x + 26, y), font, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
        y += 24
    cv2.drawMarker(canvas, (x + 9, y - 5), STOP_BGR, cv2.MARKER_TILTED_CROSS, 14, 2)
    cv2.putText(canvas, "first cell the footprint may not reach", (x + 26, y), font, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
    y += 30
    if free is not None:
        text = f"free ahead {free.distance_m:.2f} m" + (f" ({free.reason})" if free.reason else " (clear)")
        cv2.putText(canvas, text, (x, y), font, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
        y += 24
    bar = int(round(px_per_m))
    cv2.line(canvas, (x, y), (x + bar, y), TEXT_BGR, 3)
    cv2.putText(canvas, "1 m", (x + bar + 8, y + 5), font, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
    return canvas


__all__ = ["CostmapPicture", "NoCostmapError", "draw_costmap_at"]
