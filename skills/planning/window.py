"""Which part of the grid a plan searches: padded out to far goals, cropped to what has been seen."""

from __future__ import annotations

import numpy as np

from common.gridmap import GridGeometry, OutsideGridError

# A goal that would grow the planning grid beyond this is refused: BFS over a larger area costs
# seconds, and a goal that far from the map is a typo more often than a destination.
MAX_PLANNING_EXTENT_M = 200.0


def cover_points(geometry: GridGeometry, points: list[tuple[float, float]], margin_m: float = 2.0
                 ) -> tuple[tuple[tuple[int, int], tuple[int, int]], GridGeometry]:
    """Padding (np.pad widths: rows, cols) that puts every point inside the grid, and the new geometry.

    Pad the log-odds with 0 (unknown) and the obstacle mask with False (goals beyond the map).

    Beyond the mapped area nothing is known, which is exactly what unknown cells say; the planner's
    second pass may route through them and the replan policy corrects the route as the map grows.
    """
    g = geometry
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    c = g.cell_size_m
    x0, y0 = g.origin_x_m, g.origin_y_m
    x1, y1 = x0 + g.width * c, y0 + g.height * c
    pad_left = max(0, int(np.ceil((x0 - (min(xs) - margin_m)) / c)))
    pad_right = max(0, int(np.ceil((max(xs) + margin_m - x1) / c)))
    pad_down = max(0, int(np.ceil((y0 - (min(ys) - margin_m)) / c)))
    pad_up = max(0, int(np.ceil((max(ys) + margin_m - y1) / c)))
    widths = ((pad_down, pad_up), (pad_left, pad_right))
    if not (pad_left or pad_right or pad_down or pad_up):
        return widths, geometry
    new = GridGeometry(c, g.width + pad_left + pad_right, g.height + pad_down + pad_up,
                       x0 - pad_left * c, y0 - pad_down * c)
    if max(new.width, new.height) * c > MAX_PLANNING_EXTENT_M:
        raise OutsideGridError(f"goal is more than {MAX_PLANNING_EXTENT_M:.0f} m from the mapped area")
    return widths, new


def planning_window(log_odds: np.ndarray, geometry: GridGeometry, points: list[tuple[float, float]],
                    margin_m: float = 2.0) -> tuple[slice, slice]:
    """Rows and columns that hold every known cell and the given points, plus a margin.

    Searching the whole 20 x 20 m grid costs several times more than the part the robot has seen;
    a route that leaves the seen area by more than the margin would run through unknown space
    beyond it, which replanning could only correct after a long detour.
    """
    known = log_odds != 0.0
    rows = np.flatnonzero(known.any(axis=1))
    cols = np.flatnonzero(known.any(axis=0))
    pr, pc = geometry.cell_of(np.array([p[0] for p in points]), np.array([p[1] for p in points]))
    m = int(np.ceil(margin_m / geometry.cell_size_m))
    r_lo = min([int(pr.min())] + ([int(rows[0])] if len(rows) else [])) - m
    r_hi = max([int(pr.max())] + ([int(rows[-1])] if len(rows) else [])) + m + 1
    c_lo = min([int(pc.min())] + ([int(cols[0])] if len(cols) else [])) - m
    c_hi = max([int(pc.max())] + ([int(cols[-1])] if len(cols) else [])) + m + 1
    return (slice(max(0, r_lo), min(geometry.height, r_hi)), slice(max(0, c_lo), min(geometry.width, c_hi)))


def crop(geometry: GridGeometry, rows: slice, cols: slice) -> GridGeometry:
    """The geometry of ``geometry[rows, cols]``: same cells, origin moved to the window's corner."""
    c = geometry.cell_size_m
    return GridGeometry(c, cols.stop - cols.start, rows.stop - rows.start,
                        geometry.origin_x_m + cols.start * c, geometry.origin_y_m + rows.start * c)
