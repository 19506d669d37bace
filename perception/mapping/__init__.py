"""Occupancy mapping: depth frames + map-frame poses -> count or log-odds grid.

The grid is published as it is (``map/grid``, log-odds); obstacles are grown by the robot's
footprint on the receiving side, in the planner's costmap (``skills/planning/costmap.py``).
"""

from perception.mapping.binning import BandConfig, FrameBins
from perception.mapping.grids import CountConfig, CountGrid, GrowingGrid, LogOddsConfig, LogOddsGrid, MapFullError
from perception.mapping.mapper import Mapper, MapperConfig, MapperStats

__all__ = [
    "BandConfig", "FrameBins", "CountConfig", "CountGrid", "GrowingGrid", "LogOddsConfig", "LogOddsGrid",
    "MapFullError", "Mapper", "MapperConfig", "MapperStats",
]
