"""Occupancy mapping: depth frames + map-frame poses -> count or log-odds grid, and inflation."""

from perception.mapping.binning import BandConfig, FrameBins
from perception.mapping.grids import (CountConfig, CountGrid, GrowingGrid, LogOddsConfig, LogOddsGrid,
                                      MapFullError)
from perception.mapping.inflation import inflate, inflate_block, inflate_radius, occupied_from_log_odds
from perception.mapping.mapper import Mapper, MapperConfig, MapperStats

__all__ = [
    "BandConfig", "FrameBins", "CountConfig", "CountGrid", "GrowingGrid", "LogOddsConfig", "LogOddsGrid",
    "MapFullError", "inflate", "inflate_block", "inflate_radius", "occupied_from_log_odds", "Mapper",
    "MapperConfig", "MapperStats",
]
