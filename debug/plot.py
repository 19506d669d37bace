"""The PNG of a run: last grid, planned paths over time, trajectories, goal, where things went wrong.

Drawn with OpenCV on a numpy image (map x to the right, map y up), with a legend and a 1 m scale bar.
SLAM's trajectory and the simulator's truth (robot_map) are drawn side by side, so perception faults
and decision faults can be told apart at a glance. The people of a simulated run (their trail and where
they ended up) and the objects placed during it (sim/truth `objects`) are drawn too: the robot reacted
to them, and the map alone may no longer show them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.gridmap import FREE, OCCUPIED, GridGeometry, classify, msg_to_grid
from common.recording import RecordedMessage
from debug.scan import ScannedRecording, scan

PLOT_TOPICS = ("map/grid", "plan/path", "slam/pose", "sim/truth", "slam/tracking", "perception/control",
               "executive/status")

# BGR colours.
FREE_BGR = (250, 250, 250)
UNKNOWN_BGR = (200, 200, 200)
OCCUPIED_BGR = (40, 40, 40)
SLAM_BGR = (200, 90, 20)
TRUTH_BGR = (40, 160, 40)
PATH_OLD_BGR = np.array([230, 200, 255], dtype=float)
PATH_NEW_BGR = np.array([170, 0, 170], dtype=float)
GOAL_BGR = (0, 0, 220)
PAUSE_BGR = (0, 140, 255)
LOST_BGR = (0, 0, 255)
TEXT_BGR = (20, 20, 20)
PERSON_BGR = (170, 160, 0)  # teal: apart from every other colour here (orange is the rate pause)
PLACED_BGR = (30, 90, 170)  # brown outlines: boxes and cylinders that appeared or moved during the run
HALO_BGR = (255, 255, 255)


class NothingToPlotError(ValueError):
    """A recording without a grid or any pose: there is no map to draw on."""


@dataclass
class PlotSummary:
    path: Path
    width_px: int
    height_px: int
    px_per_m: float
    paths: int
    slam_poses: int
    truth_poses: int
    rate_pauses: int
    tracking_losses: int


@dataclass
class _View:
    """Map metres -> image pixels for the plotted region."""

    x0_m: float
    y1_m: float
    px_per_m: float

    def px(self, x_m, y_m) -> np.ndarray:
        cols = (np.asarray(x_m) - self.x0_m) * self.px_per_m
        rows = (self.y1_m - np.asarray(y_m)) * self.px_per_m
        return np.stack([cols, rows], axis=-1).round().astype(np.int32)


def _region(log_odds: np.ndarray | None, geometry: GridGeometry | None, points: np.ndarray,
            margin_m: float = 0.5) -> tuple[float, float, float, float]:
    """Extent (x0, y0, x1, y1) covering the known cells and every plotted point."""
    xs = [points[:, 0]] if len(points) else []
    ys = [points[:, 1]] if len(points) else []
    if log_odds is not None and geometry is not None:
        known = classify(log_odds) != 1
        if known.any():
            rows, cols = np.nonzero(known)
            cx, cy = geometry.centre_of(rows, cols)
            xs.append(np.array([cx.min(), cx.max()]))
            ys.append(np.array([cy.min(), cy.max()]))
    if not xs:
        raise NothingToPlotError("the recording has no grid and no poses to plot")
    allx, ally = np.concatenate(xs), np.concatenate(ys)
    return (float(allx.min()) - margin_m, float(ally.min()) - margin_m,
            float(allx.max()) + margin_m, float(ally.max()) + margin_m)


def _grid_image(log_odds: np.ndarray, geometry: GridGeometry, view: _View, size: tuple[int, int]) -> np.ndarray:
    """The grid resampled onto the image (nearest cell), unknown outside it."""
    width, height = size
    cols = np.arange(width)
    rows = np.arange(height)
    x = view.x0_m + (cols + 0.5) / view.px_per_m
    y = view.y1_m - (rows + 0.5) / view.px_per_m
    r, _ = geometry.cell_of(np.zeros_like(y), y)
    _, c = geometry.cell_of(x, np.zeros_like(x))
    inside = geometry.contains(r[:, None], c[None, :])
    cls = np.full((height, width), 1, dtype=np.uint8)
    rr = np.clip(r, 0, geometry.height - 1)
    cc = np.clip(c, 0, geometry.width - 1)
    cls[inside] = classify(log_odds)[rr[:, None], cc[None, :]][inside]
    img = np.empty((height, width, 3), dtype=np.uint8)
    img[:] = UNKNOWN_BGR
    img[cls == FREE] = FREE_BGR
    img[cls == OCCUPIED] = OCCUPIED_BGR
    return img


def _pose_at(times_ns: np.ndarray, xy: np.ndarray, t_ns: int) -> np.ndarray | None:
    if len(times_ns) == 0:
        return None
    i = int(np.clip(np.searchsorted(times_ns, t_ns, side="right") - 1, 0, len(times_ns) - 1))
    return xy[i]


@dataclass
class _Track:
    """One person or placed object over the run: map poses at the log times of the truths naming it."""

    kind: str
    t_ns: np.ndarray
    pose: np.ndarray  # (N, 3): x_m, y_m, yaw_rad
    radius_m: float
    size_xy_m: tuple[float, float]

    def extent_px(self, px_per_m: float) -> float:
        """Half its width on the image, for the name's place."""
        return (self.radius_m or 0.5 * math.hypot(*self.size_xy_m)) * px_per_m


@dataclass
class _Run:
    """Everything drawn, with log times so a video can show it up to any instant."""

    grids: list[tuple[int, RecordedMessage]]  # (log time, message), decoded when drawn
    paths: list[tuple[int, np.ndarray]]
    slam_t: np.ndarray
    slam_xy: np.ndarray
    truth_t: np.ndarray
    truth_xy: np.ndarray
    pauses_ns: list[int]
    losses_ns: list[int]
    goal: tuple[float, float] | None
    objects: dict[str, _Track]  # people and placed objects by name, in the order they first appear

    @property
    def has_people(self) -> bool:
        return any(o.kind == "person" for o in self.objects.values())

    @property
    def has_placed(self) -> bool:
        return any(o.kind != "person" for o in self.objects.values())


def _tracks(seen: dict[str, tuple[list[int], list[tuple[float, float, float]], m.SimObject]]) -> dict[str, _Track]:
    """Each object's sightings as arrays, with its shape as last seen."""
    return {name: _Track(last.kind, np.array(t, dtype=np.int64), np.array(poses, dtype=float).reshape(-1, 3),
                         last.radius_m, (last.size_x_m, last.size_y_m))
            for name, (t, poses, last) in seen.items()}


def _collect(rec: ScannedRecording) -> _Run:
    grids, paths, slam_t, slam_xy, truth_t, truth_xy = [], [], [], [], [], []
    pauses_ns: list[int] = []
    losses_ns: list[int] = []
    goal = None
    last_tracking = None
    seen: dict[str, tuple[list[int], list[tuple[float, float, float]], m.SimObject]] = {}
    for r in rec.messages:
        t = r.log_time_ns
        if r.topic == "map/grid":
            grids.append((t, r))
        elif r.topic == "plan/path":
            p = r.decode()
            if p.ok and len(p.points):
                paths.append((t, np.array([(q.x, q.y) for q in p.points], dtype=float)))
            goal = (p.goal.x, p.goal.y)
        elif r.topic == "slam/pose":
            p = r.decode()
            slam_t.append(t)
            slam_xy.append((p.robot.x_m, p.robot.y_m))
        elif r.topic == "sim/truth":
            tr = r.decode()
            truth_t.append(t)
            truth_xy.append((tr.robot_map.x_m, tr.robot_map.y_m))
            for o in tr.objects:
                times, poses, _ = seen.setdefault(o.name, ([], [], o))
                times.append(t)
                poses.append((o.pose_map.x_m, o.pose_map.y_m, o.pose_map.yaw_rad))
                seen[o.name] = (times, poses, o)
        elif r.topic == "slam/tracking":
            state = r.decode().state
            if state == m.TrackingStatus.LOST and last_tracking != m.TrackingStatus.LOST:
                losses_ns.append(t)
            last_tracking = state
        elif r.topic == "perception/control":
            if r.decode().action == m.PerceptionControl.PAUSE_MAPPING:
                pauses_ns.append(t)
        elif r.topic == "executive/status":
            st = r.decode()
            if st.HasField("goal"):
                goal = (st.goal.x, st.goal.y)
    return _Run(grids, paths, np.array(slam_t, dtype=np.int64), np.array(slam_xy, dtype=float).reshape(-1, 2),
                np.array(truth_t, dtype=np.int64), np.array(truth_xy, dtype=float).reshape(-1, 2),
                pauses_ns, losses_ns, goal, _tracks(seen))


def _grid_at(run: _Run, until_ns: int | None):
    chosen = None
    for t, r in run.grids:
        if until_ns is not None and t > until_ns:
            break
        chosen = r
    return None if chosen is None else msg_to_grid(chosen.decode())


def _view_for(run: _Run, max_side_px: int, px_per_m: float | None) -> tuple[_View, int, int]:
    log_odds, geometry = _grid_at(run, None) or (None, None)
    pts = [run.slam_xy, run.truth_xy] + [p for _, p in run.paths]
    if run.goal is not None:
        pts.append(np.array([run.goal]))
    for o in run.objects.values():  # the whole of each shape, wherever it went
        reach = o.radius_m or 0.5 * math.hypot(*o.size_xy_m)
        pts += [o.pose[:, :2] - reach, o.pose[:, :2] + reach]
    x0, y0, x1, y1 = _region(log_odds, geometry, np.concatenate(pts))
    scale = px_per_m or min(120.0, max_side_px / max(x1 - x0, y1 - y0))
    return _View(x0, y1, scale), int(math.ceil((x1 - x0) * scale)), int(math.ceil((y1 - y0) * scale))


def _background(run: _Run, view: _View, size: tuple[int, int], until_ns: int | None) -> np.ndarray:
    grid = _grid_at(run, until_ns)
    if grid is None:
        return np.full((size[1], size[0], 3), UNKNOWN_BGR, dtype=np.uint8)
    return _grid_image(grid[0], grid[1], view, size)


def _overlay(img: np.ndarray, run: _Run, view: _View, until_ns: int | None) -> int:
    """Draw paths, trajectories and markers up to ``until_ns`` (None: all); returns paths drawn."""
    scale = view.px_per_m
    thick = max(1, int(round(scale / 40)))
    marker = 5 * thick + 4
    paths = [p for t, p in run.paths if until_ns is None or t <= until_ns]
    slam_n = len(run.slam_t) if until_ns is None else int(np.searchsorted(run.slam_t, until_ns, side="right"))
    truth_n = len(run.truth_t) if until_ns is None else int(np.searchsorted(run.truth_t, until_ns, side="right"))
    slam, truth = run.slam_xy[:slam_n], run.truth_xy[:truth_n]
    labels = _draw_objects(img, run, view, until_ns, thick, run.truth_t[truth_n - 1] if truth_n else None)
    for i, p in enumerate(paths):
        f = (i + 1) / len(paths)
        colour = tuple(int(v) for v in PATH_OLD_BGR * (1 - f) + PATH_NEW_BGR * f)
        cv2.polylines(img, [view.px(p[:, 0], p[:, 1])], False, colour, thick + (1 if i == len(paths) - 1 else 0),
                      cv2.LINE_AA)
    if len(truth) > 1:
        cv2.polylines(img, [view.px(truth[:, 0], truth[:, 1])], False, TRUTH_BGR, thick, cv2.LINE_AA)
    if len(slam) > 1:
        cv2.polylines(img, [view.px(slam[:, 0], slam[:, 1])], False, SLAM_BGR, thick, cv2.LINE_AA)
    if len(slam):
        cv2.circle(img, tuple(int(v) for v in view.px(*slam[0])), 3 * thick + 2, SLAM_BGR, -1, cv2.LINE_AA)
    for t_ns in run.pauses_ns:
        at = _pose_at(run.slam_t, run.slam_xy, t_ns)
        if at is not None and (until_ns is None or t_ns <= until_ns):
            c = view.px(*at)
            tri = np.array([c + (0, -marker), c + (-marker, marker), c + (marker, marker)], dtype=np.int32)
            cv2.polylines(img, [tri], True, PAUSE_BGR, thick + 1, cv2.LINE_AA)
    for t_ns in run.losses_ns:
        at = _pose_at(run.slam_t, run.slam_xy, t_ns)
        if at is not None and (until_ns is None or t_ns <= until_ns):
            cv2.drawMarker(img, tuple(int(v) for v in view.px(*at)), LOST_BGR, cv2.MARKER_TILTED_CROSS,
                           2 * marker, thick + 1, cv2.LINE_AA)
    if run.goal is not None:
        g = tuple(int(v) for v in view.px(*run.goal))
        cv2.circle(img, g, marker, GOAL_BGR, thick + 1, cv2.LINE_AA)
        cv2.drawMarker(img, g, GOAL_BGR, cv2.MARKER_CROSS, marker, thick, cv2.LINE_AA)
    for text, where in labels:  # last, so no line crosses a name
        _label(img, text, where)
    return len(paths)


def _draw_objects(img: np.ndarray, run: _Run, view: _View, until_ns: int | None, thick: int,
                  now_ns: int | None) -> list[tuple[str, tuple[int, int]]]:
    """People as their trail and a disc of their size where they are; placed objects as outlines.

    Drawn under the robot's lines (which stay readable across a person's disc); returns each name with
    where it goes. Up to ``until_ns`` something not in the truth of ``now_ns`` is gone: only its trail shows.
    """
    labels = []
    scale = view.px_per_m
    for name, o in run.objects.items():
        n = len(o.t_ns) if until_ns is None else int(np.searchsorted(o.t_ns, until_ns, side="right"))
        if n == 0:
            continue
        x, y, yaw = o.pose[n - 1]
        c = view.px(x, y)
        if o.kind == "person" and n > 1:
            cv2.polylines(img, [view.px(o.pose[:n, 0], o.pose[:n, 1])], False, PERSON_BGR, max(1, thick - 1),
                          cv2.LINE_AA)
        if until_ns is not None and now_ns is not None and o.t_ns[n - 1] < now_ns:
            continue
        if o.kind == "person":
            _disc(img, (int(c[0]), int(c[1])), max(2, int(round(o.radius_m * scale))), PERSON_BGR)
        elif o.kind == "cylinder":
            cv2.circle(img, (int(c[0]), int(c[1])), max(2, int(round(o.radius_m * scale))), PLACED_BGR, thick + 1,
                       cv2.LINE_AA)
        else:
            hx, hy = 0.5 * o.size_xy_m[0], 0.5 * o.size_xy_m[1]
            corners = np.array([(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)])
            rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
            world = corners @ rot.T + (x, y)
            cv2.polylines(img, [view.px(world[:, 0], world[:, 1])], True, PLACED_BGR, thick + 1, cv2.LINE_AA)
        off = int(round(o.extent_px(scale))) + 4
        labels.append((name, (int(c[0]) + off, int(c[1]) - off)))
    return labels


def _disc(img: np.ndarray, centre: tuple[int, int], radius_px: int, bgr: tuple[int, int, int],
          alpha: float = 0.55) -> None:
    """A see-through filled circle with a solid rim: the map cells a person stood on stay visible."""
    mask = np.zeros(img.shape[:2], dtype=np.uint8)
    cv2.circle(mask, centre, radius_px, 255, -1, cv2.LINE_AA)
    inside = mask > 0
    weight = mask[inside, None].astype(float) / 255.0 * alpha
    img[inside] = (img[inside] * (1.0 - weight) + np.array(bgr, dtype=float) * weight).round().astype(np.uint8)
    cv2.circle(img, centre, radius_px, bgr, 1, cv2.LINE_AA)


def _label(img: np.ndarray, text: str, at: tuple[int, int]) -> None:
    """A name beside its object, kept on the image, legible on any cell (a white halo)."""
    font, size = cv2.FONT_HERSHEY_SIMPLEX, 0.45
    (w, h), _ = cv2.getTextSize(text, font, size, 1)
    x = min(max(at[0], 2), img.shape[1] - w - 2)
    y = min(max(at[1], h + 2), img.shape[0] - 3)
    cv2.putText(img, text, (x, y), font, size, HALO_BGR, 3, cv2.LINE_AA)
    cv2.putText(img, text, (x, y), font, size, TEXT_BGR, 1, cv2.LINE_AA)


def render_run(rec: ScannedRecording, max_side_px: int = 1400, px_per_m: float | None = None
               ) -> tuple[np.ndarray, PlotSummary]:
    """The run's picture as a BGR image, and what it shows."""
    run = _collect(rec)
    if not run.grids and not len(run.slam_xy) and not len(run.truth_xy):
        raise NothingToPlotError("the recording has no grid and no poses to plot")
    view, width, height = _view_for(run, max_side_px, px_per_m)
    img = _background(run, view, (width, height), None)
    n_paths = _overlay(img, run, view, None)
    img = _decorate(img, view.px_per_m, rec, n_paths, extras=_legend_extras(run))
    summary = PlotSummary(Path(rec.path), img.shape[1], img.shape[0], view.px_per_m, n_paths, len(run.slam_xy),
                          len(run.truth_xy), len(run.pauses_ns), len(run.losses_ns))
    return img, summary


def render_video(rec: ScannedRecording, out_mp4: str | Path, speed: float = 4.0, fps: float = 15.0,
                 max_side_px: int = 900) -> int:
    """The run drawn as it unfolded, ``speed`` times real time; returns the frames written."""
    run = _collect(rec)
    if not run.grids and not len(run.slam_xy) and not len(run.truth_xy):
        raise NothingToPlotError("the recording has no grid and no poses to plot")
    view, width, height = _view_for(run, max_side_px, None)
    step_ns = int(speed / fps * 1e9)
    frames = 0
    writer = None
    background, background_grid = None, -1
    try:
        for t_ns in range(rec.start_ns, rec.end_ns + step_ns, step_ns):
            grids_seen = sum(1 for t, _ in run.grids if t <= t_ns)
            if grids_seen != background_grid or background is None:  # None only before the first
                background, background_grid = _background(run, view, (width, height), t_ns), grids_seen
            img = background.copy()
            n_paths = _overlay(img, run, view, t_ns)
            img = _decorate(img, view.px_per_m, rec, n_paths, f"t = {(t_ns - rec.start_ns) / 1e9:6.1f} s",
                            _legend_extras(run))
            if writer is None:
                writer = cv2.VideoWriter(str(out_mp4), cv2.VideoWriter.fourcc(*"mp4v"), fps,
                                         (img.shape[1], img.shape[0]))
                if not writer.isOpened():
                    raise OSError(f"could not open {out_mp4} for writing (no mp4v encoder?)")
            writer.write(img)
            frames += 1
    finally:
        if writer is not None:
            writer.release()
    return frames


def _legend_extras(run: _Run) -> list[tuple[str, tuple[int, int, int], str]]:
    """Legend entries of what only some runs have (a run without them keeps its picture as it was)."""
    extras: list[tuple[str, tuple[int, int, int], str]] = []
    if run.has_people:
        extras.append(("person", PERSON_BGR, "people: trail, last position"))
    if run.has_placed:
        extras.append(("placed", PLACED_BGR, "objects placed during the run"))
    return extras


def _decorate(img: np.ndarray, px_per_m: float, rec: ScannedRecording, n_paths: int, when: str = "",
              extras: list[tuple[str, tuple[int, int, int], str]] | None = None) -> np.ndarray:
    """Title band above, legend and scale bar on a band below (never over the map)."""
    h, w = img.shape[:2]
    entries = [("line", SLAM_BGR, "slam/pose trajectory"), ("line", TRUTH_BGR, "sim/truth robot_map"),
               ("line", tuple(int(v) for v in PATH_NEW_BGR), f"planned paths ({n_paths}, older lighter)"),
               ("goal", GOAL_BGR, "goal"), ("pause", PAUSE_BGR, "rate pause (mapping paused)"),
               ("lost", LOST_BGR, "tracking lost"), ("box", OCCUPIED_BGR, "occupied"),
               ("box", FREE_BGR, "free"), ("box", UNKNOWN_BGR, "unknown"), *(extras or ())]
    band = 110 + 26 * max(0, (len(entries) + 2) // 3 - 3)
    width = max(w, 760)
    out = np.full((h + band + 30, width, 3), 255, dtype=np.uint8)
    out[30:30 + h, :w] = img
    title = f"{rec.path.name}: {rec.duration_s:.1f} s" + (f"   {when}" if when else "")
    cv2.putText(out, title, (8, 21), cv2.FONT_HERSHEY_SIMPLEX, 0.6, TEXT_BGR, 1, cv2.LINE_AA)
    y = 30 + h + 22
    for k, (kind, colour, text) in enumerate(entries):
        x = 10 + (k % 3) * 250
        yy = y + (k // 3) * 26
        if kind == "line":
            cv2.line(out, (x, yy - 5), (x + 28, yy - 5), colour, 3, cv2.LINE_AA)
        elif kind == "goal":
            cv2.circle(out, (x + 14, yy - 5), 7, colour, 2, cv2.LINE_AA)
        elif kind == "pause":
            cv2.polylines(out, [np.array([(x + 14, yy - 13), (x + 6, yy + 3), (x + 22, yy + 3)], np.int32)],
                          True, colour, 2, cv2.LINE_AA)
        elif kind == "lost":
            cv2.drawMarker(out, (x + 14, yy - 5), colour, cv2.MARKER_TILTED_CROSS, 14, 2, cv2.LINE_AA)
        elif kind == "person":
            cv2.line(out, (x, yy - 5), (x + 20, yy - 5), colour, 1, cv2.LINE_AA)
            cv2.circle(out, (x + 22, yy - 5), 6, colour, -1, cv2.LINE_AA)
        elif kind == "placed":
            cv2.rectangle(out, (x + 6, yy - 12), (x + 22, yy + 2), colour, 2)
        else:
            cv2.rectangle(out, (x + 6, yy - 12), (x + 22, yy + 2), colour, -1)
            cv2.rectangle(out, (x + 6, yy - 12), (x + 22, yy + 2), TEXT_BGR, 1)
        cv2.putText(out, text, (x + 36, yy), cv2.FONT_HERSHEY_SIMPLEX, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
    bar_px = int(round(px_per_m))
    bx, by = width - bar_px - 20, 30 + h + band - 14
    cv2.rectangle(out, (bx, by - 6), (bx + bar_px, by), TEXT_BGR, -1)
    cv2.putText(out, "1 m", (bx + bar_px // 2 - 12, by - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.45, TEXT_BGR, 1,
                cv2.LINE_AA)
    return out


def plot_recording(path: str | Path, out_png: str | Path, max_side_px: int = 1400) -> PlotSummary:
    """Draw a recording's run and write it as a PNG."""
    img, summary = render_run(scan(path, PLOT_TOPICS), max_side_px)
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out_png), img):
        raise OSError(f"could not write {out_png}")
    summary.path = out_png
    return summary


def video_recording(path: str | Path, out_mp4: str | Path, speed: float = 4.0) -> int:
    """Write the run as an MP4 (the PNG's drawing, growing over time); returns the frames written."""
    Path(out_mp4).parent.mkdir(parents=True, exist_ok=True)
    return render_video(scan(path, PLOT_TOPICS), out_mp4, speed)
