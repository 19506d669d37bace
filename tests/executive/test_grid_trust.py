"""A fake or insane map is refused and counted, never planned on (real Zenoh sessions, sim clock)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bus.wait import wait_for_match
from common.gridmap import MAX_GRID_CELLS, BadGridError, GridGeometry, grid_to_msg, msg_to_grid
from tests.executive.harness import ExecutiveHarness, open_room


def _grid(width: int, height: int, cell: float = 0.05):
    return grid_to_msg(np.full((height, width), -2.0, np.float32), GridGeometry(cell, width, height, -1.0, -1.0), 0)


@pytest.mark.parametrize("spoil, why", [
    (lambda g: setattr(g.cell_size, "x", math.nan), "cell size"),
    (lambda g: (setattr(g.cell_size, "x", math.inf), setattr(g.cell_size, "y", math.inf)), "cell size"),
    (lambda g: setattr(g.pose.position, "x", math.nan), "origin"),
    (lambda g: setattr(g.pose.position, "y", 1e308), "origin"),
    (lambda g: (setattr(g.pose.orientation, "z", 0.7071), setattr(g.pose.orientation, "w", 0.7071)), "axis-aligned"),
])
def test_non_finite_or_rotated_geometry_is_refused(spoil, why):
    g = _grid(20, 10)
    spoil(g)
    with pytest.raises(BadGridError, match=why):
        msg_to_grid(g)


def test_a_grid_above_the_cell_limit_is_refused_before_its_cells_are_touched():
    side = int(math.isqrt(MAX_GRID_CELLS)) + 1
    with pytest.raises(BadGridError, match=f"above the limit of {MAX_GRID_CELLS}"):
        msg_to_grid(_grid(side, side))
    arr, geo = msg_to_grid(_grid(1000, 1000))  # exactly at the limit is fine
    assert arr.shape == (1000, 1000)


def test_the_executive_refuses_grids_from_a_stranger_and_insane_grids_and_counts_them(bus_pair):
    h = ExecutiveHarness(bus_pair)
    try:
        good, geometry = open_room()
        h.send_grid(good, geometry)
        h.tick()
        assert h.exe.inputs.take(h.clock.now_ns()).grid.geometry == geometry
        # A stranger's all-free map of another place, under a name that may not publish grids.
        stranger = h.world.publisher("map/grid")
        assert wait_for_match(stranger)
        fake = _grid(400, 400, 0.1)
        stranger.publish(fake)
        # An all-free 10 MB map from a node that calls itself "perception".
        huge = _grid(1600, 1600)
        h.send("map/grid", huge)  # arrives (it is well-formed)...
        h.tick()
        snap = h.exe.inputs.take(h.clock.now_ns())
        assert snap.grid.geometry == geometry  # ...but neither replaced the real map
        stats = h.exe.stats()["map/grid"]
        assert stats["refused"] >= 2, stats
        assert h.exe.inputs.bad_grids >= 1 and "above the limit" in h.exe.inputs.last_bad_grid
        d = h.exe.diagnostics()
        assert any(t.topic == "map/grid" and t.refused >= 2 for t in d.topics)
    finally:
        h.close()
