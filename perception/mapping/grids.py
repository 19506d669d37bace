"""Occupancy grids that integrate :class:`~perception.mapping.binning.FrameBins`.

Both grids publish the same way: ``log_odds()`` returns float32 in the bus encoding of
``common.gridmap`` (positive = occupied, negative = free, 0 = unknown).

Origin handling: the grids **grow**. When the camera's reach would leave the grid, the grid is
extended on that side by whole steps of ``grow_step_m`` (default 5 m), keeping every cell it
already has; its ``geometry`` (origin, width, height) changes accordingly and every published
grid carries its own geometry. Cells are never shifted or forgotten, so map coordinates stay
valid for the planner. ``max_size_m`` bounds the growth: beyond it :class:`MapFullError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from common.camera import D455_DEPTH_SIGMA_PER_M2
from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from perception.mapping.binning import FrameBins, suppress_range_smear
from perception.mapping.raycast import cast_free, select_rays


def _margin_coeff(config, cell_size_m: float) -> float:
    """Ray shortening in cells per cell^2 of length: sigmas * k * range_m^2 / cell = coeff * length_cells^2."""
    return config.clear_margin_sigmas * config.depth_sigma_k_per_m * cell_size_m


class MapFullError(RuntimeError):
    """The grid would have to grow beyond its configured maximum size."""


class GrowingGrid:
    """Named cell layers on one :class:`GridGeometry` that grow together."""

    def __init__(self, geometry: GridGeometry, grow_step_m: float = 5.0, max_size_m: float = 200.0) -> None:
        self.geometry = geometry
        self.grow_step_m = grow_step_m
        self.max_size_m = max_size_m
        self._layers: dict[str, tuple[np.ndarray, float]] = {}  # array, its unseen (fill) value

    def _add_layer(self, name: str, dtype, fill) -> np.ndarray:
        array = np.full(self.geometry.shape, fill, dtype=dtype)
        self._layers[name] = (array, fill)
        return array

    def layer(self, name: str) -> np.ndarray:
        return self._layers[name][0]

    def ensure_covers(self, x_min_m: float, y_min_m: float, x_max_m: float, y_max_m: float) -> bool:
        """Grow so the rectangle lies inside the grid; True when the grid grew."""
        g = self.geometry
        step = max(1, int(round(self.grow_step_m / g.cell_size_m)))
        rows, cols = g.cell_of(np.array([x_min_m, x_max_m]), np.array([y_min_m, y_max_m]))
        (row_lo, row_hi), (col_lo, col_hi) = rows.tolist(), cols.tolist()
        grow = [
            step * math.ceil(-row_lo / step) if row_lo < 0 else 0,
            step * math.ceil((row_hi - g.height + 1) / step) if row_hi >= g.height else 0,
            step * math.ceil(-col_lo / step) if col_lo < 0 else 0,
            step * math.ceil((col_hi - g.width + 1) / step) if col_hi >= g.width else 0,
        ]
        if not any(grow):
            return False
        new_height = g.height + grow[0] + grow[1]
        new_width = g.width + grow[2] + grow[3]
        if max(new_height, new_width) * g.cell_size_m > self.max_size_m + 1e-9:
            raise MapFullError(
                f"the map would grow to {new_width * g.cell_size_m:.0f} x {new_height * g.cell_size_m:.0f} m, "
                f"beyond the {self.max_size_m:.0f} m limit (camera near ({x_min_m:.1f}, {y_min_m:.1f}) m)"
            )
        self.geometry = replace(g, width=new_width, height=new_height,
                                origin_x_m=g.origin_x_m - grow[2] * g.cell_size_m,
                                origin_y_m=g.origin_y_m - grow[0] * g.cell_size_m)
        for name, (array, fill) in self._layers.items():
            padded = np.pad(array, ((grow[0], grow[1]), (grow[2], grow[3])), constant_values=fill)
            self._layers[name] = (padded, fill)
        return True

    def clear_disc(self, x_m: float, y_m: float, radius_m: float) -> int:
        """Every layer back to its unseen value within ``radius_m`` of a map point; known cells cleared."""
        g = self.geometry
        rows, cols = np.ogrid[0:g.height, 0:g.width]
        cx, cy = g.centre_of(rows, cols)
        disc = (cx - x_m) ** 2 + (cy - y_m) ** 2 <= radius_m ** 2
        known = 0
        for array, fill in self._layers.values():
            known = max(known, int(np.count_nonzero(disc & (array != fill))))
            array[disc] = fill
        return known

    def window_slice(self, bins: FrameBins) -> tuple[slice, slice]:
        h, w = bins.band_points.shape
        return slice(bins.row0, bins.row0 + h), slice(bins.col0, bins.col0 + w)

    def integrate(self, bins: FrameBins) -> dict[str, float]:  # pragma: no cover - interface
        raise NotImplementedError

    def log_odds(self) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class CountConfig:
    noise_threshold_points: float = 40.0  # accumulated full-resolution points before a cell is occupied
    samples_per_cell: float = 2.5
    clear_margin_sigmas: float = 2.0  # rays stop this many depth-noise sigmas short of their end
    depth_sigma_k_per_m: float = D455_DEPTH_SIGMA_PER_M2  # sigma = k * range^2


class CountGrid(GrowingGrid):
    """The thesis' count method (section 6.1-6.2): points accumulate per cell, a cell is occupied
    once its count passes a noise threshold, and a separate known-free layer collects the cells
    crossed by rays that stop at the first occupied cell. Occupied wins over free."""

    def __init__(self, geometry: GridGeometry, config: CountConfig | None = None, **grow) -> None:
        super().__init__(geometry, **grow)
        self.config = config or CountConfig()
        self._add_layer("counts", np.float32, 0.0)
        self._add_layer("known_free", bool, False)

    @property
    def counts(self) -> np.ndarray:
        return self.layer("counts")

    @property
    def occupied(self) -> np.ndarray:
        return self.counts >= self.config.noise_threshold_points

    @property
    def known_free(self) -> np.ndarray:
        return self.layer("known_free") & ~self.occupied

    def integrate(self, bins: FrameBins) -> dict[str, float]:
        rows, cols = self.window_slice(bins)
        counts = self.counts[rows, cols]
        counts += bins.band_points
        stop = counts >= self.config.noise_threshold_points
        rays = select_rays(np.flatnonzero(bins.seen), stop.shape[1], bins.camera_rc)
        free = cast_free(stop, rays, bins.camera_rc, self.config.samples_per_cell,
                         _margin_coeff(self.config, bins.window.cell_size_m))
        self.layer("known_free")[rows, cols] |= free
        return {"rays": float(len(rays)), "free_cells": float(free.sum())}

    def log_odds(self) -> np.ndarray:
        out = np.zeros(self.geometry.shape, dtype=np.float32)
        out[self.layer("known_free")] = LOGODDS_MIN
        out[self.occupied] = LOGODDS_MAX
        return out


@dataclass(frozen=True)
class LogOddsConfig:
    """Bayesian update (thesis section 6.3) with OctoMap's hit/miss values as the start."""

    hit_logodds: float = 0.85  # one "full" hit ...
    points_per_hit: float = 20.0  # ... is this many full-resolution points; more points add more ...
    max_hit_logodds: float = 1.7  # ... up to this much per frame
    min_points: float = 4.0  # fewer points in a cell in one frame are noise: no hit
    miss_logodds: float = -0.41  # once per frame for every cell a ray crossed
    clamp_min: float = LOGODDS_MIN
    clamp_max: float = LOGODDS_MAX
    samples_per_cell: float = 2.5
    clear_margin_sigmas: float = 2.0  # rays stop this many depth-noise sigmas short of their end
    depth_sigma_k_per_m: float = D455_DEPTH_SIGMA_PER_M2  # sigma = k * range^2
    stop_above: float | None = None  # cells already this certain also stop rays (None: only this frame's hits)
    # The D455 measures nothing nearer than 0.4 m: a cell seen occupied that is now this close to the
    # camera is not cleared by rays passing over it (its depth is invalid, not free). 0.4 m + a cell.
    blind_range_m: float = 0.5
    smear_ratio: float = 0.5  # drop hits with < this fraction of a neighbour's points along the ray (0: off)


class LogOddsGrid(GrowingGrid):
    """l_new = l_old + l_observation per cell, clamped; prior 0 (p = 0.5), unseen cells unchanged.

    A cell with at least ``min_points`` in-band points this frame gets a hit proportional to its
    point count; every other cell that a ray from the camera crossed before the frame's first hit
    gets one miss. A cell hit this frame is never missed in the same frame, so a thin leg is
    not erased by the rays that graze it, and a cell with evidence of an obstacle inside the camera's
    blind range (``blind_range_m``) is not missed at all: being too close to see it is no evidence it
    went away. Before that, cells that only hold the depth-noise spill
    of a neighbouring surface are dropped (``smear_ratio``), and every ray stops
    ``clear_margin_sigmas`` noise sigmas short of its end point.
    """

    def __init__(self, geometry: GridGeometry, config: LogOddsConfig | None = None, **grow) -> None:
        super().__init__(geometry, **grow)
        self.config = config or LogOddsConfig()
        self._add_layer("log_odds", np.float32, 0.0)

    def integrate(self, bins: FrameBins) -> dict[str, float]:
        c = self.config
        rows, cols = self.window_slice(bins)
        points = suppress_range_smear(bins.band_points, bins.camera_rc, c.smear_ratio)
        hit = points >= c.min_points
        window = self.layer("log_odds")[rows, cols]
        stop = hit if c.stop_above is None else hit | (window > c.stop_above)
        rays = select_rays(np.flatnonzero(bins.seen), hit.shape[1], bins.camera_rc)
        free = cast_free(stop, rays, bins.camera_rc, c.samples_per_cell, _margin_coeff(c, bins.window.cell_size_m))
        delta = np.where(hit, np.minimum(points * np.float32(c.hit_logodds / c.points_per_hit),
                                         np.float32(c.max_hit_logodds)), np.float32(0.0))
        delta[free & ~hit] = c.miss_logodds
        if c.blind_range_m > 0:
            rows_i, cols_i = np.ogrid[0:window.shape[0], 0:window.shape[1]]
            cell = bins.window.cell_size_m
            r0, c0 = bins.camera_rc
            near = ((rows_i + 0.5 - r0) ** 2 + (cols_i + 0.5 - c0) ** 2) * cell * cell < c.blind_range_m ** 2
            delta[near & (window > 0) & (delta < 0)] = 0.0  # remembered, not cleared, in the blind zone
        window += delta
        np.clip(window, c.clamp_min, c.clamp_max, out=window)
        return {"rays": float(len(rays)), "free_cells": float(free.sum()), "hit_cells": float(hit.sum())}

    def log_odds(self) -> np.ndarray:
        return self.layer("log_odds").copy()
