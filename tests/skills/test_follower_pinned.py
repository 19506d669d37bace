"""The carrot follower's commands on representative situations, pinned as it decided them before its per-tick
maths was rewritten in floats and its free-space checks were given shortcuts: open floor, a corner
(turning in place), space not seen yet (limited by free space), a box beside the path (looking, and the
footprint check on the arc), the approach to the goal; both laws, after three control steps each.

The tolerance is a millionth of a millionth: decisions (mode, speed limit) must not move at all, and a
rerun on this machine compares the commands bit for bit besides.
"""

from __future__ import annotations

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from skills.control import CarrotFollower, FollowerParams
from skills.control.free_space import FootprintCheck
from skills.planning.costmap import build_costmap

GEOMETRY = GridGeometry(0.1, 80, 40, -1.0, -2.0)  # x -1..7, y -2..2
DT_S = 1.0 / 15.0


def _corridor(free_until_x_m: float, box: tuple[float, float, float, float] | None = None) -> np.ndarray:
    log_odds = np.zeros(GEOMETRY.shape, dtype=np.float32)
    x, y = GEOMETRY.centre_of(*np.indices(GEOMETRY.shape))
    log_odds[(x < free_until_x_m) & (np.abs(y) < 1.5)] = LOGODDS_MIN
    if box is not None:
        x0, y0, x1, y1 = box
        log_odds[(x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)] = LOGODDS_MAX
    return log_odds


CASES = {
    "open": (_corridor(6.0), [[0.0, 0.0], [5.0, 0.0]], [(0.0, 0.0, 0.0), (0.4, 0.05, 0.1), (2.0, -0.1, -0.2)]),
    "corner": (_corridor(6.0), [[0.0, 0.0], [1.0, 0.0], [1.0, 1.2]], [(0.5, 0.0, 0.0), (0.95, 0.0, 0.2),
                                                                    (1.0, 0.05, 1.2)]),
    "unseen": (_corridor(1.2), [[0.0, 0.0], [2.0, 0.0]], [(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.85, 0.0, 0.6)]),
    "box": (_corridor(6.0, (1.0, 0.25, 1.6, 0.9)), [[0.0, 0.0], [0.9, 0.0], [1.8, 0.1], [1.8, 1.4]],
            [(0.6, 0.0, 0.3), (0.9, 0.05, 0.5), (1.7, 0.1, 1.4)]),
    "goal": (_corridor(6.0), [[0.0, 0.0], [1.0, 0.0]], [(0.6, 0.0, 0.0), (0.8, 0.02, 0.0), (0.9, 0.0, 0.0)]),
}

# (law, case, pose): (speed m/s, yaw rate rad/s, mode, what ends the free distance)
PINNED = {
    ("thesis", "open", (0.0, 0.0, 0.0)): (0.11279709097649342, 0.0, "", ""),
    ("thesis", "open", (0.4, 0.05, 0.1)): (0.17244926164510574, -0.09031321126116215, "", ""),
    ("thesis", "open", (2.0, -0.1, -0.2)): (0.09464216142665731, 0.18667673367222362, "turning in place", ""),
    ("thesis", "corner", (0.5, 0.0, 0.0)): (0.11279709097649342, 0.0, "", ""),
    ("thesis", "corner", (0.95, 0.0, 0.2)): (0.061904356045456084, 0.23624167490536746, "turning in place", ""),
    ("thesis", "corner", (1.0, 0.05, 1.2)): (0.03397383092265389, 0.29695116814734185, "turning in place", ""),
    ("thesis", "unseen", (0.0, 0.0, 0.0)): (0.11279709097649342, 0.0, "", "not seen free"),
    ("thesis", "unseen", (0.5, 0.0, 0.0)): (0.1747014470219495, 0.0, "", "not seen free"),
    ("thesis", "unseen", (0.85, 0.0, 0.6)): (0.15000000000000013, -0.23624167490536746, "limited by free space",
                                             "not seen free"),
    ("thesis", "box", (0.6, 0.0, 0.3)): (0.10775917687706481, -0.135356509171792, "", "occupied"),
    ("thesis", "box", (0.9, 0.05, 0.5)): (0.0, -0.31052690215991474, "looking", "occupied"),
    ("thesis", "box", (1.7, 0.1, 1.4)): (0.05000000000000002, -0.4066624521309599, "limited by the footprint check",
                                         "occupied"),
    ("thesis", "goal", (0.6, 0.0, 0.0)): (0.11279709097649342, 0.0, "", ""),
    ("thesis", "goal", (0.8, 0.02, 0.0)): (0.13747747169465716, -0.044969336250200366, "", ""),
    ("thesis", "goal", (0.9, 0.0, 0.0)): (0.1130482664923128, -0.02467969500153487, "", ""),
    ("rpp", "open", (0.0, 0.0, 0.0)): (0.11279709097649342, 0.0, "", ""),
    ("rpp", "open", (0.4, 0.05, 0.1)): (0.11468520017256979, -0.12533010108499268, "", ""),
    ("rpp", "open", (2.0, -0.1, -0.2)): (0.06294057234247895, 0.16745905707708292, "turning in place", ""),
    ("rpp", "corner", (0.5, 0.0, 0.0)): (0.11279709097649342, 0.0, "", ""),
    ("rpp", "corner", (0.95, 0.0, 0.2)): (0.061904356045456084, 0.23624167490536746, "turning in place", ""),
    ("rpp", "corner", (1.0, 0.05, 1.2)): (0.03397383092265389, 0.29695116814734185, "turning in place", ""),
    ("rpp", "unseen", (0.0, 0.0, 0.0)): (0.11279709097649342, 0.0, "", "not seen free"),
    ("rpp", "unseen", (0.5, 0.0, 0.0)): (0.1747014470219495, 0.0, "", "not seen free"),
    ("rpp", "unseen", (0.85, 0.0, 0.6)): (0.12082140319261717, -0.12533010108499265, "", "not seen free"),
    ("rpp", "box", (0.6, 0.0, 0.3)): (0.05301249214940258, -0.12533010108499268, "", "occupied"),
    ("rpp", "box", (0.9, 0.05, 0.5)): (0.0, -0.305024292733652, "looking", "occupied"),
    ("rpp", "box", (1.7, 0.1, 1.4)): (0.022559418195298685, -0.4035076374112446, "", "occupied"),
    ("rpp", "goal", (0.6, 0.0, 0.0)): (0.11279709097649342, 0.0, "", ""),
    ("rpp", "goal", (0.8, 0.02, 0.0)): (0.13747747169465716, -0.1116802880955381, "", ""),
    ("rpp", "goal", (0.9, 0.0, 0.0)): (0.1130482664923128, -0.061291441629164486, "", ""),
}


@pytest.mark.parametrize("law", ["thesis", "rpp"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_commands_are_the_pinned_ones(law, case):
    log_odds, path, poses = CASES[case]
    costmap = build_costmap(log_odds, GEOMETRY)
    follower = CarrotFollower(FollowerParams(law=law))
    for pose in poses:
        for _ in range(3):
            cmd = follower.update(pose, np.array(path), DT_S, check=FootprintCheck(costmap, pose))
        speed, yaw_rate, mode, reason = PINNED[(law, case, pose)]
        assert (cmd.mode, cmd.free.reason if cmd.free else None) == (mode, reason), pose
        assert cmd.speed_mps == pytest.approx(speed, rel=1e-12, abs=1e-15), pose
        assert cmd.yaw_rate_rps == pytest.approx(yaw_rate, rel=1e-12, abs=1e-15), pose
