"""map_while_stationary: stand still while the map fills (thesis: 7.5 s = 5 mapping periods)."""

from __future__ import annotations

from py_trees.common import Status

from bus_schemas import sk8o_msgs_pb2 as m
from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "map_while_stationary",
    params=[
        Param("duration_s", "float", unit="s", default=7.5, min=0.0, max=120.0,
              doc="hold zero velocity this long while mapping integrates (7.5 s = 5 mapping periods)"),
        Param("min_known_cells", "int", unit="cells", default=0, min=0,
              doc="succeed earlier once the grid has this many known cells (0: wait the full duration)"),
    ],
    doc="Hold zero velocity while the map fills; SUCCESS after duration_s or once min_known_cells are known.",
    reads=(),
    writes=(),
)


@behaviour_for("map_while_stationary")
class MapWhileStationary(Skill):
    """Hold zero velocity while mapping integrates.

    Reads: the grid input (known cells). Writes: zero `cmd/auto`; a RESUME_MAPPING request on start.
    SUCCESS after `duration_s`, or earlier once `min_known_cells` (> 0) cells are known. Never fails.
    Halted: zero command (the default).
    """

    def initialise(self) -> None:
        self._start_ns = self.ctx.now_ns
        self.ctx.request_perception(m.PerceptionControl.RESUME_MAPPING, "mapping while stationary")

    def update(self) -> Status:
        self.ctx.drive(0.0, 0.0, self.name)
        grid = self.ctx.inputs.grid
        known = grid.known_cells() if grid is not None else 0
        elapsed_s = (self.ctx.now_ns - self._start_ns) / 1e9
        wanted = self.params["min_known_cells"]
        if elapsed_s >= self.params["duration_s"] or (wanted > 0 and known >= wanted):
            self.say(f"mapped {known} cells in {elapsed_s:.1f} s")
            return Status.SUCCESS
        self.say(f"mapping: {known} known cells, {elapsed_s:.1f}/{self.params['duration_s']:.1f} s")
        return Status.RUNNING
