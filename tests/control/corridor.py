"""The corridor grid the free-space tests share: seen free within |y| < 1.5 m up to a distance, unknown
beyond, optionally a thin occupied wall across it."""

from __future__ import annotations

import numpy as np

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry


def corridor(geometry: GridGeometry, free_until_x_m: float, wall_x_m: float | None = None) -> np.ndarray:
    log_odds = np.zeros(geometry.shape, dtype=np.float32)
    x, y = geometry.centre_of(*np.indices(geometry.shape))
    log_odds[(x < free_until_x_m) & (np.abs(y) < 1.5)] = LOGODDS_MIN
    if wall_x_m is not None:
        log_odds[(np.abs(x - wall_x_m) < 0.05) & (np.abs(y) < 1.5)] = LOGODDS_MAX
    return log_odds
