"""The mapping chain of one robot: floor, ray table, grid and per-stage timings.

``Mapper.integrate(frame, T_map_camera)`` runs: project (depth -> map-frame points), bin (points ->
window counts), update (rays + grid). The pose must already be in the map frame; the floor
estimate turns the first camera pose of a localiser into it (:meth:`Mapper.T_map_camera_from_world`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from common.camera import Intrinsics, RgbdFrame
from common.gridmap import GridGeometry
from perception.depth_filter import remove_speckles
from perception.floor import FloorEstimate
from perception.mapping.binning import BandConfig, bin_projected, project_depth
from perception.mapping.grids import CountConfig, CountGrid, GrowingGrid, LogOddsConfig, LogOddsGrid
from perception.pointcloud import RayTable

METHODS = ("logodds", "count")


@dataclass(frozen=True)
class MapperConfig:
    """How frames become a map. Defaults reproduce the thesis: 10 cm cells, 20 x 20 m, band 0.05-1 m."""

    method: str = "logodds"
    cell_size_m: float = 0.1
    size_x_m: float = 20.0
    size_y_m: float = 20.0
    stride: int = 1
    band: BandConfig = field(default_factory=BandConfig)
    logodds: LogOddsConfig = field(default_factory=LogOddsConfig)
    count: CountConfig = field(default_factory=CountConfig)
    grow_step_m: float = 5.0
    max_size_m: float = 200.0
    # Drop small islands of inconsistent depth (shiny surfaces) before mapping. Off by default:
    # it costs about as much as the rest of the update at stride 1 (see benchmarks/mapping.py).
    speckle_filter: bool = False
    speckle_max_px: int = 40  # at full resolution; scaled by 1/stride^2

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"unknown mapping method {self.method!r}; use one of {', '.join(METHODS)}")
        if self.stride < 1:
            raise ValueError(f"pixel stride must be >= 1, got {self.stride}")


@dataclass
class MapperStats:
    """Counters and the last frame's stage timings (ms) for the node's stats."""

    frames: int = 0
    grid_growths: int = 0
    last_ms: dict[str, float] = field(default_factory=dict)
    total_ms: dict[str, float] = field(default_factory=dict)
    last_counts: dict[str, float] = field(default_factory=dict)

    def mean_ms(self) -> dict[str, float]:
        return {k: v / max(self.frames, 1) for k, v in self.total_ms.items()}


class Mapper:
    """Integrates RGB-D frames with map-frame camera poses into one occupancy grid."""

    def __init__(self, config: MapperConfig | None = None, floor: FloorEstimate | None = None) -> None:
        self.config = config or MapperConfig()
        self.floor = floor
        self.stats = MapperStats()
        geometry = GridGeometry.centred(self.config.size_x_m, self.config.size_y_m, self.config.cell_size_m)
        grow = {"grow_step_m": self.config.grow_step_m, "max_size_m": self.config.max_size_m}
        if self.config.method == "logodds":
            self.grid: GrowingGrid = LogOddsGrid(geometry, self.config.logodds, **grow)
        else:
            self.grid = CountGrid(geometry, self.config.count, **grow)
        self._rays: RayTable | None = None
        self._reach_per_depth = 1.0

    @property
    def geometry(self) -> GridGeometry:
        return self.grid.geometry

    def log_odds(self) -> np.ndarray:
        """float32 grid in the bus encoding (common.gridmap), whichever method is in use."""
        return self.grid.log_odds()

    def T_map_camera_from_world(self, T_world_camera: np.ndarray) -> np.ndarray:
        """Map-frame pose from a localiser whose world frame is its first camera pose."""
        if self.floor is None:
            raise RuntimeError("the floor is not initialised: no map frame to express the pose in")
        return self.floor.T_map_camera @ T_world_camera

    def _ray_table(self, intrinsics: Intrinsics) -> RayTable:
        if self._rays is None or self._rays.intrinsics != intrinsics:
            self._rays = RayTable.build(intrinsics, self.config.stride)
            self._reach_per_depth = self._rays.max_range_per_depth
        return self._rays

    def integrate(self, frame: RgbdFrame, T_map_camera: np.ndarray) -> dict[str, float]:
        """Add one frame seen from ``T_map_camera``; returns this frame's stage timings in ms."""
        T_map_camera = np.asarray(T_map_camera, dtype=float)
        if T_map_camera.shape != (4, 4) or not np.isfinite(T_map_camera).all():
            raise ValueError(f"T_map_camera must be a finite 4x4 transform, got shape {T_map_camera.shape}")
        t0 = time.perf_counter()
        rays = self._ray_table(frame.intrinsics)
        band = self.config.band
        cam_x, cam_y = float(T_map_camera[0, 3]), float(T_map_camera[1, 3])
        reach_m = band.clear_max_m * self._reach_per_depth + self.config.cell_size_m
        if self.grid.ensure_covers(cam_x - reach_m, cam_y - reach_m, cam_x + reach_m, cam_y + reach_m):
            self.stats.grid_growths += 1
        window, row0, col0 = self._window(cam_x, cam_y, reach_m)
        depth = rays.sample(frame.depth_mm)
        timings = {}
        if self.config.speckle_filter:
            depth = remove_speckles(np.ascontiguousarray(depth),
                                    max(1, self.config.speckle_max_px // (self.config.stride ** 2)))
            timings["speckle_ms"] = (time.perf_counter() - t0) * 1e3
        projected = project_depth(depth, rays, T_map_camera, already_sampled=True)
        t1 = time.perf_counter()
        bins = bin_projected(projected, window, row0, col0, (cam_x, cam_y), band, self.config.stride)
        t2 = time.perf_counter()
        counts = self.grid.integrate(bins)
        t3 = time.perf_counter()
        timings["project_ms"] = (t1 - t0) * 1e3 - timings.get("speckle_ms", 0.0)
        timings.update(bin_ms=(t2 - t1) * 1e3, update_ms=(t3 - t2) * 1e3, total_ms=(t3 - t0) * 1e3)
        self.stats.frames += 1
        self.stats.last_ms = timings
        self.stats.last_counts = counts
        for key, value in timings.items():
            self.stats.total_ms[key] = self.stats.total_ms.get(key, 0.0) + value
        return timings

    def _window(self, cam_x: float, cam_y: float, reach_m: float) -> tuple[GridGeometry, int, int]:
        """The cells within ``reach_m`` of the camera, as a sub-grid aligned with the map grid."""
        g = self.geometry
        rows, cols = g.cell_of(np.array([cam_x - reach_m, cam_x + reach_m]),
                               np.array([cam_y - reach_m, cam_y + reach_m]))
        row0, row1 = max(int(rows[0]), 0), min(int(rows[1]) + 1, g.height)
        col0, col1 = max(int(cols[0]), 0), min(int(cols[1]) + 1, g.width)
        window = GridGeometry(g.cell_size_m, col1 - col0, row1 - row0,
                              g.origin_x_m + col0 * g.cell_size_m, g.origin_y_m + row0 * g.cell_size_m)
        return window, row0, col0
