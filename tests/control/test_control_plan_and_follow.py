"""Plan around an obstacle, then drive the plan in closed loop: the robot keeps its clearance."""

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from sim.dynamics import Sk8oDynamics
from skills.control import CarrotFollower, FollowerParams
from skills.planning import plan_path

DT_S = 1.0 / 15.0
ROBOT_RADIUS_M = 0.16


@pytest.mark.parametrize("planner", ["bfs", "astar"])
@pytest.mark.parametrize("law", ["thesis", "rpp"])
def test_robot_drives_a_planned_detour_without_touching_the_wall(law, planner):
    geometry = GridGeometry.centred(8.0, 8.0, 0.1)
    grid = np.full(geometry.shape, LOGODDS_MIN, dtype=np.float32)
    wall_y = np.linspace(-1.5, 1.0, 60)
    rows, cols = geometry.cell_of(np.full(wall_y.size, 1.5), wall_y)
    grid[rows, cols] = LOGODDS_MAX
    plan = plan_path(grid, geometry, (0.0, 0.0), (3.0, 0.0), planner=planner)
    assert plan.ok, plan.reason

    follower = CarrotFollower(FollowerParams(law=law))
    dynamics = Sk8oDynamics(start_pose=(0.0, 0.0, 0.0), seed=3)
    state = dynamics.state
    wall_rows, wall_cols = np.nonzero(grid > 1.0)
    wall_x, wall_y = geometry.centre_of(wall_rows, wall_cols)
    nearest_m = np.inf
    for _ in range(int(90.0 / DT_S)):
        cmd = follower.update((state.x, state.y, state.yaw), plan.path_xy, DT_S)
        if cmd.done:
            break
        state = dynamics.step(cmd.speed_mps, cmd.yaw_rate_rps, DT_S)
        # Distance from the robot centre to the nearest wall cell's edge (half a cell in).
        gap = np.hypot(wall_x - state.x, wall_y - state.y).min() - geometry.cell_size_m / 2
        nearest_m = min(nearest_m, gap)
    assert cmd.done
    assert np.hypot(state.x - plan.path_xy[-1, 0], state.y - plan.path_xy[-1, 1]) <= 0.1
    assert nearest_m > ROBOT_RADIUS_M
