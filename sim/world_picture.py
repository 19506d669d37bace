"""A top-down picture of a world: true occupancy, where the robot can go, the start and the goals.

Drawn from the same rasterised check as :func:`sim.reachability.check_reachable`, so what the
picture shows as reachable is what the check accepts: white is reachable, light grey free but cut
off from the start, pink the grown obstacles the footprint's centre may not enter, black the
obstacles. North (world +y) is up.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from sim.reachability import Reachability, goal_problems, reachability
from sim.world import World

CELL_M = 0.025
"""Picture cell: 40 pixels a metre keeps 2 cm legs visible."""
# BGR colours.
OCCUPIED_BGR = (30, 30, 30)
GROWN_BGR = (215, 200, 245)
CUT_OFF_BGR = (200, 200, 200)
REACHABLE_BGR = (252, 252, 252)
START_BGR = (200, 90, 20)
GOAL_OK_BGR = (40, 160, 40)
GOAL_BAD_BGR = (0, 0, 220)
TEXT_BGR = (20, 20, 20)


def world_picture(world: World, reach: Reachability | None = None) -> np.ndarray:
    """The picture as a BGR image (rows from north to south)."""
    reach = reach or reachability(world, cell_m=CELL_M)
    geometry = reach.geometry
    image = np.empty((*reach.occupied.shape, 3), dtype=np.uint8)
    image[:] = CUT_OFF_BGR
    image[reach.blocked] = GROWN_BGR
    image[reach.reachable] = REACHABLE_BGR
    image[reach.occupied] = OCCUPIED_BGR
    image = np.ascontiguousarray(image[::-1])
    ppm = 1.0 / geometry.cell_size_m

    def px(x: float, y: float) -> tuple[int, int]:
        return (int(round((x - geometry.origin_x_m) * ppm)),
                int(round(geometry.height - (y - geometry.origin_y_m) * ppm)))

    x0, y0, yaw = world.start_pose
    tip = px(x0 + 0.6 * np.cos(yaw), y0 + 0.6 * np.sin(yaw))
    cv2.circle(image, px(x0, y0), int(0.16 * ppm), START_BGR, 2, cv2.LINE_AA)
    cv2.arrowedLine(image, px(x0, y0), tip, START_BGR, 3, cv2.LINE_AA, tipLength=0.35)
    bad = goal_problems(world)
    for name, (gx, gy) in world.goals.items():
        colour = GOAL_BAD_BGR if name in bad else GOAL_OK_BGR
        centre = px(gx, gy)
        cv2.circle(image, centre, max(4, int(0.12 * ppm)), colour, -1, cv2.LINE_AA)
        cv2.putText(image, name, (centre[0] + 8, centre[1] - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, colour, 1,
                    cv2.LINE_AA)
    # A 1 m scale bar and the title.
    h = image.shape[0]
    cv2.line(image, (10, h - 12), (10 + int(ppm), h - 12), TEXT_BGR, 3)
    cv2.putText(image, "1 m", (14 + int(ppm), h - 7), cv2.FONT_HERSHEY_SIMPLEX, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
    title = f"{world.name}: black obstacles, pink grown by {reach.inflation_m:.2f} m, white reachable"
    cv2.putText(image, title, (8, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, TEXT_BGR, 1, cv2.LINE_AA)
    return image


def write_world_picture(world: World, path: str | Path) -> Path:
    """Write the picture as a PNG; OSError when it cannot be written."""
    path = Path(path)
    ok, data = cv2.imencode(".png", world_picture(world))
    if not ok:
        raise OSError(f"{path}: PNG encoding failed")
    path.write_bytes(data.tobytes())
    return path
