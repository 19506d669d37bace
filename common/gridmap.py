"""The one place that converts between grid cells and map coordinates.

A grid is row-major: cell (i, j) is row i (along map y), column j (along map x). Cell (0, 0)'s
lower-left corner sits at the map point ``origin_xy``; cell centres are half a cell in. This
matches ``foxglove.Grid`` (row = y, column = x, pose = the grid's corner), so the arrays can be
published without transposing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from foxglove_schemas_protobuf.Grid_pb2 import Grid


class OutsideGridError(ValueError):
    """A map point or cell lies outside the grid."""


@dataclass(frozen=True)
class GridGeometry:
    """Size and placement of a 2-D grid in the map frame."""

    cell_size_m: float
    width: int  # columns, along map x
    height: int  # rows, along map y
    origin_x_m: float
    origin_y_m: float

    @classmethod
    def centred(cls, size_x_m: float = 20.0, size_y_m: float = 20.0, cell_size_m: float = 0.1,
                centre_x_m: float = 0.0, centre_y_m: float = 0.0) -> "GridGeometry":
        """A grid of the given extent centred on a map point (the thesis' 20 x 20 m at 10 cm)."""
        width = int(round(size_x_m / cell_size_m))
        height = int(round(size_y_m / cell_size_m))
        return cls(cell_size_m, width, height,
                   centre_x_m - width * cell_size_m / 2.0,
                   centre_y_m - height * cell_size_m / 2.0)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.height, self.width)

    @overload
    def cell_of(self, x_m: float, y_m: float) -> tuple[np.int64, np.int64]: ...
    @overload
    def cell_of(self, x_m: np.ndarray, y_m: np.ndarray) -> tuple[NDArray[np.int64], NDArray[np.int64]]: ...
    def cell_of(self, x_m: float | np.ndarray, y_m: float | np.ndarray
                ) -> tuple[np.int64, np.int64] | tuple[NDArray[np.int64], NDArray[np.int64]]:
        """(row, col) integer indices of map points; arrays in, arrays out. No bounds check."""
        col = np.floor((np.asarray(x_m) - self.origin_x_m) / self.cell_size_m).astype(np.int64)
        row = np.floor((np.asarray(y_m) - self.origin_y_m) / self.cell_size_m).astype(np.int64)
        return row, col

    @overload
    def centre_of(self, row: int | np.integer[Any], col: int | np.integer[Any]) -> tuple[float, float]: ...
    @overload
    def centre_of(self, row: np.ndarray, col: np.ndarray) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def centre_of(self, row: int | np.integer[Any] | np.ndarray, col: int | np.integer[Any] | np.ndarray
                  ) -> tuple[float, float] | tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Map (x, y) of cell centres."""
        x = self.origin_x_m + (np.asarray(col) + 0.5) * self.cell_size_m
        y = self.origin_y_m + (np.asarray(row) + 0.5) * self.cell_size_m
        return x, y

    @overload
    def contains(self, row: int | np.integer[Any], col: int | np.integer[Any]) -> np.bool_: ...
    @overload
    def contains(self, row: np.ndarray, col: np.ndarray) -> NDArray[np.bool_]: ...
    def contains(self, row: int | np.integer[Any] | np.ndarray, col: int | np.integer[Any] | np.ndarray
                 ) -> np.bool_ | NDArray[np.bool_]:
        row = np.asarray(row)
        col = np.asarray(col)
        return (row >= 0) & (row < self.height) & (col >= 0) & (col < self.width)

    def checked_cell(self, x_m: float, y_m: float) -> tuple[int, int]:
        """Cell of one map point, or :class:`OutsideGridError` naming the point and the grid."""
        row, col = self.cell_of(x_m, y_m)
        if not self.contains(row, col):
            raise OutsideGridError(
                f"point ({x_m:.2f}, {y_m:.2f}) m is outside the grid "
                f"x [{self.origin_x_m:.2f}, {self.origin_x_m + self.width * self.cell_size_m:.2f}] "
                f"y [{self.origin_y_m:.2f}, {self.origin_y_m + self.height * self.cell_size_m:.2f}] m"
            )
        return int(row), int(col)


# --- Occupancy on the bus -------------------------------------------------------------------
# Every grid on `map/grid` is a foxglove.Grid with one FLOAT32 field "log_odds" per cell.
# The count method publishes the same field (occupied -> LOGODDS_MAX, known free -> LOGODDS_MIN,
# unknown -> 0) so that consumers classify one way whatever method made the map.
LOGODDS_FIELD = "log_odds"
LOGODDS_MIN = -2.0
LOGODDS_MAX = 3.5
OCCUPIED_ABOVE = 0.85  # log-odds above this is an obstacle (one confident hit)
FREE_BELOW = -0.4  # log-odds below this is known free (about one clear miss)

FREE = 0
UNKNOWN = 1
OCCUPIED = 2


def classify(log_odds: np.ndarray, occupied_above: float = OCCUPIED_ABOVE,
             free_below: float = FREE_BELOW) -> np.ndarray:
    """uint8 FREE / UNKNOWN / OCCUPIED per cell from log-odds."""
    out = np.full(log_odds.shape, UNKNOWN, dtype=np.uint8)
    out[log_odds < free_below] = FREE
    out[log_odds > occupied_above] = OCCUPIED
    return out


def grid_to_msg(log_odds: np.ndarray, geometry: GridGeometry, stamp_ns: int, frame_id: str = "map") -> Grid:
    """foxglove.Grid carrying a float32 log-odds array laid out as ``geometry`` says."""
    from foxglove_schemas_protobuf.Grid_pb2 import Grid
    from foxglove_schemas_protobuf.PackedElementField_pb2 import PackedElementField

    if log_odds.shape != geometry.shape:
        raise ValueError(f"grid array shape {log_odds.shape} != geometry {geometry.shape}")
    msg = Grid()
    msg.timestamp.FromNanoseconds(int(stamp_ns))
    msg.frame_id = frame_id
    msg.pose.position.x = geometry.origin_x_m
    msg.pose.position.y = geometry.origin_y_m
    msg.pose.orientation.w = 1.0
    msg.column_count = geometry.width
    msg.cell_size.x = geometry.cell_size_m
    msg.cell_size.y = geometry.cell_size_m
    msg.cell_stride = 4
    msg.row_stride = 4 * geometry.width
    msg.fields.append(PackedElementField(name=LOGODDS_FIELD, offset=0, type=PackedElementField.FLOAT32))
    msg.data = np.ascontiguousarray(log_odds, dtype="<f4").tobytes()
    return msg


class BadGridError(ValueError):
    """A grid message that does not describe a float32 log-odds grid."""


# Limits on what a grid message may describe (docs/architecture.md, Trust on the bus). A grid
# beyond them is refused before its cells are touched: a valid but huge map would stall the
# executive, and a non-finite or far-away origin would put the robot nowhere.
MAX_GRID_CELLS = 1_000_000  # e.g. 100 x 100 m at 10 cm, 50 x 50 m at 5 cm
MIN_CELL_SIZE_M = 0.005
MAX_CELL_SIZE_M = 2.0
MAX_ORIGIN_M = 10_000.0


def check_grid_geometry(msg: Grid) -> None:
    """BadGridError unless the message's size, cell size, origin and orientation are sane."""
    width = msg.column_count
    cells = len(msg.data) // 4
    if cells > MAX_GRID_CELLS:
        raise BadGridError(f"grid of {cells} cells is above the limit of {MAX_GRID_CELLS}")
    cx, cy = msg.cell_size.x, msg.cell_size.y
    if not (math.isfinite(cx) and math.isfinite(cy) and MIN_CELL_SIZE_M <= cx <= MAX_CELL_SIZE_M):
        raise BadGridError(f"grid cell size {cx} x {cy} m is not in [{MIN_CELL_SIZE_M}, {MAX_CELL_SIZE_M}] m")
    p = msg.pose.position
    if not all(math.isfinite(v) and abs(v) <= MAX_ORIGIN_M for v in (p.x, p.y, p.z)):
        raise BadGridError(f"grid origin ({p.x}, {p.y}, {p.z}) is not finite or beyond {MAX_ORIGIN_M:g} m")
    q = msg.pose.orientation
    unset = (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 0.0)
    if not unset and not (abs(abs(q.w) - 1.0) < 1e-6 and max(abs(q.x), abs(q.y), abs(q.z)) < 1e-6):
        raise BadGridError("grid must be axis-aligned with the map (identity orientation)")
    if width > MAX_GRID_CELLS:
        raise BadGridError(f"grid of {width} columns is above the limit of {MAX_GRID_CELLS} cells")


def msg_to_grid(msg: Grid) -> tuple[np.ndarray, GridGeometry]:
    """Inverse of :func:`grid_to_msg`; raises :class:`BadGridError` on an inconsistent or insane message."""
    check_grid_geometry(msg)
    fields = {f.name: f for f in msg.fields}
    if LOGODDS_FIELD not in fields or msg.cell_stride != 4 or msg.column_count <= 0:
        raise BadGridError("grid must have one float32 'log_odds' field with cell_stride 4")
    width = msg.column_count
    if msg.row_stride != 4 * width or len(msg.data) % msg.row_stride != 0:
        raise BadGridError(f"grid data of {len(msg.data)} bytes does not fit rows of {width} cells")
    height = len(msg.data) // msg.row_stride
    if msg.cell_size.x <= 0 or abs(msg.cell_size.x - msg.cell_size.y) > 1e-9:
        raise BadGridError("grid cells must be square with a positive size")
    geometry = GridGeometry(msg.cell_size.x, width, height, msg.pose.position.x, msg.pose.position.y)
    log_odds = np.frombuffer(msg.data, dtype="<f4").reshape(height, width)
    return log_odds, geometry
