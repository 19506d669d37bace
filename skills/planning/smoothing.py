"""Line-of-sight pruning of a cell path that never cuts through or touches a blocked cell.

A straight segment between two cell centres is clear when every cell it passes through is free,
including the four cells around any grid corner it passes exactly through. The cells are found
from the segment's crossings of the cell boundaries (all segments of one anchor in one array
operation), so the check is exact rather than sampled.
"""

from __future__ import annotations

import numpy as np

# How many path points ahead of an anchor one batch of shortcuts considers.
DEFAULT_WINDOW = 64
_EPS = 1e-6


def segments_clear(blocked: np.ndarray, a_rc: np.ndarray, b_rc: np.ndarray) -> np.ndarray:
    """For segments from cell centre a_rc to each b_rc (M, 2): True where no blocked cell is touched."""
    a = np.asarray(a_rc, dtype=float).reshape(1, 2)
    b = np.asarray(b_rc, dtype=float).reshape(-1, 2)
    height, width = blocked.shape
    ok = ~blocked[b[:, 0].astype(np.int64), b[:, 1].astype(np.int64)]
    ok &= not blocked[int(a[0, 0]), int(a[0, 1])]
    if b.shape[0] == 0:
        return ok
    d = b - a  # (M, 2)
    n_max = int(np.abs(d).max())
    # Parameters t in (0, 1) where each segment crosses a cell boundary (k + 0.5) on either axis.
    k = np.arange(n_max + 1)
    ts = []
    for axis in (0, 1):
        lo = np.minimum(a[0, axis], b[:, axis])
        bounds = lo[:, None] + 0.5 + k[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (bounds - a[0, axis]) / d[:, axis:axis + 1]
        ts.append(np.where((t > 0.0) & (t < 1.0), t, 0.0))  # t = 0 is the start cell: free
    t = np.concatenate(ts, axis=1)  # (M, P)
    # A crossing point lies on a boundary: the cells either side of it (both sides on both axes
    # at a corner) are the cells the segment enters or touches there.
    for axis, limit in ((0, height), (1, width)):
        coord = a[0, axis] + t * d[:, axis:axis + 1] + 0.5
        cells = (np.floor(coord - _EPS).astype(np.int64), np.floor(coord + _EPS).astype(np.int64))
        if axis == 0:
            rows = [np.clip(c, 0, limit - 1) for c in cells]
        else:
            cols = [np.clip(c, 0, limit - 1) for c in cells]
    for r in rows:
        for c in cols:
            ok &= ~blocked[r, c].any(axis=1)
    return ok


def prune_path(blocked: np.ndarray, cells: np.ndarray, window: int = DEFAULT_WINDOW) -> np.ndarray:
    """Fewest waypoints of ``cells`` such that each straight leg is clear of blocked cells.

    Greedy: from each anchor, jump to the furthest of the next ``window`` path cells that is in
    line of sight. The loop runs per kept waypoint, each step one array operation.
    """
    cells = np.asarray(cells, dtype=np.int64)
    if len(cells) <= 2:
        return cells.copy()
    kept = [0]
    i = 0
    last = len(cells) - 1
    while i < last:
        j_end = min(last, i + window)
        candidates = cells[i + 1:j_end + 1]
        clear = segments_clear(blocked, cells[i], candidates)
        clear[0] = True  # neighbouring cells of a valid path are always joinable
        i = i + 1 + int(np.flatnonzero(clear)[-1])
        kept.append(i)
    return cells[kept]
