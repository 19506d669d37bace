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
    m = b.shape[0]
    span = np.abs(b - a).max(axis=1).astype(np.int64)
    n_max = int(span.max()) if m else 0
    # Boundary k + 0.5 crossings along each axis: at most span + 1 per axis per segment.
    k = np.arange(n_max + 1)
    params = []
    for axis in (0, 1):
        d = b[:, axis] - a[0, axis]
        lo = np.minimum(a[0, axis], b[:, axis])
        bounds = np.floor(lo)[:, None] + 0.5 + k[None, :]  # (M, n_max + 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (bounds - a[0, axis]) / d[:, None]
        valid = (t > 0.0) & (t < 1.0) & (d[:, None] != 0.0)
        params.append(np.where(valid, t, np.nan))
    t = np.concatenate(params, axis=1)  # (M, P) crossing parameters, NaN = none
    ok = np.ones(m, dtype=bool)
    height, width = blocked.shape
    points = a[None, :, :] + t[:, :, None] * (b - a)[:, None, :]  # (M, P, 2)
    has = ~np.isnan(t)
    points = np.where(has[..., None], points, 0.0)
    for dr in (-_EPS, _EPS):
        for dc in (-_EPS, _EPS):
            r = np.floor(points[..., 0] + 0.5 + dr).astype(np.int64, copy=False)
            c = np.floor(points[..., 1] + 0.5 + dc).astype(np.int64, copy=False)
            inside = has & (r >= 0) & (r < height) & (c >= 0) & (c < width)
            hit = np.zeros(t.shape, dtype=bool)
            hit[inside] = blocked[r[inside], c[inside]]
            hit |= has & ~((r >= 0) & (r < height) & (c >= 0) & (c < width))
            ok &= ~hit.any(axis=1)
    end_r, end_c = b[:, 0].astype(np.int64), b[:, 1].astype(np.int64)
    ok &= ~blocked[end_r, end_c]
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
