"""Free space: straight rays on the grid from the camera to the cells a frame saw, stopping at
the first obstacle (thesis section 6.2, where Bresenham lines did this one cell at a time).

All rays of a frame are sampled at once as one ragged array (``np.repeat`` + ``np.arange``), the
first blocked sample of each ray comes from ``np.minimum.reduceat``, and every cell before it is
free. Rays to cells in nearly the same direction repeat each other, so only the furthest cell per
narrow bearing bin gets a ray: the bins are narrow enough (half a cell at the longest ray) that
neighbouring rays never leave a cell of the fan unvisited.
"""

from __future__ import annotations

import numpy as np


def select_rays(endpoints_flat: np.ndarray, width: int, origin_rc: tuple[float, float],
                bin_cells: float = 0.5) -> np.ndarray:
    """The endpoint cells (flat indices) that are furthest from the origin within their bearing bin."""
    if len(endpoints_flat) == 0:
        return endpoints_flat
    rows, cols = np.divmod(endpoints_flat, width)
    dr = rows + 0.5 - origin_rc[0]
    dc = cols + 0.5 - origin_rc[1]
    range_cells = np.hypot(dr, dc)
    resolution_rad = bin_cells / max(float(range_cells.max()), 1.0)
    bearing_bin = np.floor((np.arctan2(dr, dc) + np.pi) / resolution_rad).astype(np.int64)
    order = np.lexsort((-range_cells, bearing_bin))
    first = np.ones(len(order), dtype=bool)
    first[1:] = bearing_bin[order][1:] != bearing_bin[order][:-1]
    return endpoints_flat[order[first]]


def cast_free(stop: np.ndarray, endpoints_flat: np.ndarray, origin_rc: tuple[float, float],
              samples_per_cell: float = 2.5, range_margin_coeff: float = 0.0) -> np.ndarray:
    """bool mask of the cells crossed by rays from ``origin_rc`` (fractional row, col) to the
    centres of ``endpoints_flat``, each ray ending just before its first ``stop`` cell.

    A ray's end cell is free unless it is a stop cell. Samples falling outside the array end the ray.
    ``range_margin_coeff``: the last ``coeff * length_cells^2`` cells of a ray stay untouched, because
    depth noise grows with range squared and a noisy end point may lie behind the surface it hit.
    """
    height, width = stop.shape
    free = np.zeros(stop.shape, dtype=bool)
    if len(endpoints_flat) == 0:
        return free
    end_r, end_c = np.divmod(endpoints_flat, width)
    dr = end_r + 0.5 - origin_rc[0]
    dc = end_c + 0.5 - origin_rc[1]
    length_cells = np.hypot(dr, dc)
    samples = np.ceil(length_cells * samples_per_cell).astype(np.int64) + 1
    starts = np.zeros(len(samples), dtype=np.int64)
    np.cumsum(samples[:-1], out=starts[1:])
    ray = np.repeat(np.arange(len(samples)), samples)
    step = np.arange(int(samples.sum()), dtype=np.int64) - starts[ray]
    fraction = step / np.maximum(samples - 1, 1)[ray]
    r = np.floor(origin_rc[0] + fraction * dr[ray]).astype(np.int64)
    c = np.floor(origin_rc[1] + fraction * dc[ray]).astype(np.int64)
    inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
    flat = np.where(inside, r * width + c, 0)
    blocked = ~inside | stop.ravel()[flat]
    first_blocked = np.minimum.reduceat(np.where(blocked, step, np.iinfo(np.int64).max), starts)
    passable = step < first_blocked[ray]
    if range_margin_coeff > 0.0:
        kept = np.clip(1.0 - range_margin_coeff * length_cells, 0.0, 1.0)  # margin / length
        last_step = np.floor((samples - 1) * kept).astype(np.int64)
        passable &= step <= last_step[ray]
    free.ravel()[flat[passable]] = True
    return free


def cast_free_reference(stop: np.ndarray, endpoints_flat: np.ndarray,
                        origin_rc: tuple[float, float]) -> np.ndarray:
    """The thesis' structure, one Bresenham line per endpoint cell in plain Python (for tests and
    benchmarks): the same answer up to how a line is rasterised."""
    height, width = stop.shape
    free = np.zeros(stop.shape, dtype=bool)
    r0, c0 = int(np.floor(origin_rc[0])), int(np.floor(origin_rc[1]))
    for flat in endpoints_flat.tolist():
        r1, c1 = divmod(flat, width)
        for r, c in bresenham(r0, c0, r1, c1):
            if not (0 <= r < height and 0 <= c < width) or stop[r, c]:
                break
            free[r, c] = True
    return free


def bresenham(r0: int, c0: int, r1: int, c1: int) -> list[tuple[int, int]]:
    """Cells of the Bresenham line from (r0, c0) to (r1, c1), both included."""
    cells = []
    dr, dc = abs(r1 - r0), abs(c1 - c0)
    sr = 1 if r1 >= r0 else -1
    sc = 1 if c1 >= c0 else -1
    err = dc - dr
    r, c = r0, c0
    while True:
        cells.append((r, c))
        if r == r1 and c == c1:
            return cells
        e2 = 2 * err
        if e2 > -dr:
            err -= dr
            c += sc
        if e2 < dc:
            err += dc
            r += sr
