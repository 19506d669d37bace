"""Acceptance of the mapping chain on simulator frames with ground-truth poses (issue 4)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.ndimage as ndi
from synthetic_depth import T_world_camera_at

from common.camera import D455_640x480
from common.geometry import invert_transform
from common.gridmap import FREE, OCCUPIED, UNKNOWN, GridGeometry, classify
from perception.floor import FloorAverager, FloorNotFoundError, estimate_floor
from perception.mapping import Mapper, MapperConfig
from sim.render import Renderer
from sim.world import Cylinder, ShinyPatch, load_world

INTR = D455_640x480.scaled(320, 240)
CAMERA_HEIGHT_M = 0.45
CAMERA_PITCH_RAD = math.radians(10.0)

# A loop through the lab along its walls and desks, in the world frame (x, y).
LAB_LOOP = [(1.0, 3.0), (2.5, 2.0), (6.0, 1.5), (6.8, 3.0), (6.0, 4.5), (2.5, 4.3), (1.2, 3.0)]


def poses_along(waypoints: list[tuple[float, float]], step_m: float = 0.25) -> list[tuple[float, float, float]]:
    poses = []
    for (x0, y0), (x1, y1) in zip(waypoints[:-1], waypoints[1:], strict=True):
        yaw = math.atan2(y1 - y0, x1 - x0)
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) / step_m))
        poses += [(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, yaw) for k in range(n)]
    return poses


def integrate(world, poses, config: MapperConfig | None = None, seed: int = 1) -> Mapper:
    renderer = Renderer(world, INTR, seed=seed)
    T_map_world = invert_transform(world.T_world_map())
    mapper = Mapper(config or MapperConfig())
    for i, (x, y, yaw) in enumerate(poses):
        T_world_camera = T_world_camera_at(x, y, CAMERA_HEIGHT_M, yaw, CAMERA_PITCH_RAD)
        mapper.integrate(renderer.render(T_world_camera, stamp_ns=i), T_map_world @ T_world_camera)
    return mapper


def false_obstacle_sizes(classes: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Sizes of the groups of occupied cells more than one cell away from any true obstacle."""
    false = (classes == OCCUPIED) & ~ndi.binary_dilation(truth, iterations=1)
    labels, count = ndi.label(false, structure=np.ones((3, 3)))
    return np.bincount(labels.ravel())[1:] if count else np.zeros(0, int)


def test_single_lab_frame_shows_the_desk_island_at_its_cells() -> None:
    world = load_world("lab")
    mapper = integrate(world, [world.start_pose])
    classes = classify(mapper.log_odds())
    truth = world.occupancy(mapper.geometry)
    occupied = classes == OCCUPIED
    assert occupied.sum() > 20
    near_truth = ndi.binary_dilation(truth, iterations=1)
    assert (occupied & ~near_truth).sum() == 0, "every marked cell is within one cell of an obstacle"
    # The island's front face, 1.7 m ahead of the start, spans map y -0.45 .. 0.45 at x 2.7.
    rows, cols = mapper.geometry.cell_of(np.full(7, 2.7), np.linspace(-0.3, 0.3, 7))
    hit_columns = [occupied[r - 1:r + 2, c - 1:c + 2].any() for r, c in zip(rows, cols, strict=True)]
    assert all(hit_columns)


@pytest.mark.parametrize("method", ["logodds", "count"])
def test_drive_along_the_lab_walls_matches_the_world(method: str) -> None:
    world = load_world("lab")
    mapper = integrate(world, poses_along(LAB_LOOP), MapperConfig(method=method))
    classes = classify(mapper.log_odds())
    truth = world.occupancy(mapper.geometry)
    observed = classes != UNKNOWN
    correct = ((classes == OCCUPIED) == truth) & observed
    assert observed.sum() > 3000
    assert correct.sum() / observed.sum() >= 0.95
    sizes = false_obstacle_sizes(classes, truth)
    assert sizes.max(initial=0) <= 1


def test_robot_can_drive_off_the_initial_grid() -> None:
    world = load_world("lab")
    config = MapperConfig(size_x_m=4.0, size_y_m=4.0, grow_step_m=2.0)
    mapper = integrate(world, poses_along([(1.0, 3.0), (6.5, 3.0)], step_m=0.5), config)
    assert mapper.stats.grid_growths >= 1
    g = mapper.geometry
    assert g.origin_x_m + g.width * g.cell_size_m >= 5.5 + 5.0  # camera x 5.5 m plus clearing reach
    classes = classify(mapper.log_odds())
    truth = world.occupancy(g)
    # the east wall at map x = 7 is mapped in the grown part
    rows, cols = g.cell_of(np.array([6.95]), np.array([0.0]))
    assert (classes[rows[0] - 2:rows[0] + 3, cols[0] - 1:cols[0] + 2] == OCCUPIED).any()
    assert false_obstacle_sizes(classes, truth).max(initial=0) <= 1


def test_lab_whiteboard_stray_points_stay_out_of_the_map() -> None:
    world = load_world("lab")
    poses = [(5.2 + 0.1 * k, 3.0 + 0.05 * (k % 3), 0.0) for k in range(10)]
    mapper = integrate(world, poses)
    assert _occupied_behind_east_wall(classify(mapper.log_odds()), mapper.geometry) == 0


def _occupied_behind_east_wall(classes: np.ndarray, g: GridGeometry) -> int:
    rows, cols = np.indices(g.shape)
    x_map, _ = g.centre_of(rows, cols)
    return int((classes[x_map > 7.0 + 0.15] == OCCUPIED).sum())


def test_low_shiny_patch_stray_points_do_not_become_obstacles_with_speckle_filter() -> None:
    lab = load_world("lab")
    # Lower the whiteboard so its wrong depth falls inside the robot's height band.
    low_board = ShinyPatch("whiteboard", (8.0, 2.0), (8.0, 4.0), 0.1, 1.2, 0.3)
    world = dataclasses.replace(lab, shiny=(low_board,))
    poses = [(5.2 + 0.1 * k, 3.0 + 0.05 * (k % 3), 0.0) for k in range(10)]
    mapper = integrate(world, poses, MapperConfig(speckle_filter=True))
    classes = classify(mapper.log_odds())
    g = mapper.geometry
    rows, cols = np.indices(g.shape)
    x_map, _ = g.centre_of(rows, cols)
    behind_board = x_map > 7.0 + 0.15  # the east wall is at map x = 7.0
    assert (classes[behind_board] == OCCUPIED).sum() == 0
    # ... while the wall itself is there
    assert (classes[(x_map > 6.8) & (x_map < 7.1)] == OCCUPIED).sum() >= 10


def test_shiny_patch_really_puts_stray_points_in_the_band() -> None:
    """Guard for the test above: the lowered whiteboard does produce in-band points behind the wall."""
    from perception.pointcloud import RayTable, height_band_mask, map_points

    lab = load_world("lab")
    world = dataclasses.replace(lab, shiny=(ShinyPatch("whiteboard", (8.0, 2.0), (8.0, 4.0), 0.1, 1.2, 0.3),))
    T_world_camera = T_world_camera_at(5.2, 3.0, CAMERA_HEIGHT_M, 0.0, CAMERA_PITCH_RAD)
    frame = Renderer(world, INTR, seed=1).render(T_world_camera)
    points = map_points(frame.depth_mm, RayTable.build(INTR), invert_transform(world.T_world_map()) @ T_world_camera)
    stray = height_band_mask(points) & (points[:, 0] > 7.2)
    assert stray.sum() > 100


def test_thin_chair_leg_appears_within_five_frames() -> None:
    empty = load_world("empty")
    x0, y0, _ = empty.start_pose
    leg = Cylinder("chair_leg", (x0 + 1.8, y0 + 0.2), 0.017, 0.43, 0.0, "metal", 3)
    world = dataclasses.replace(empty, cylinders=(leg,))
    poses = [(x0 + 0.05 * k, y0, 0.0) for k in range(5)]
    mapper = integrate(world, poses)
    classes = classify(mapper.log_odds())
    row, col = mapper.geometry.checked_cell(1.8, 0.2)
    assert (classes[row - 1:row + 2, col - 1:col + 2] == OCCUPIED).any()
    assert (classes == FREE).sum() > 100


def test_floor_initialises_from_ten_sim_frames_within_a_centimetre_and_half_a_degree() -> None:
    world = load_world("lab")
    renderer = Renderer(world, INTR, seed=3)
    x, y, yaw = world.start_pose
    T_world_camera = T_world_camera_at(x, y, CAMERA_HEIGHT_M, yaw, CAMERA_PITCH_RAD)
    averager = FloorAverager(INTR, frames=10)
    result = None
    for i in range(10):
        result = averager.add(renderer.render(T_world_camera, stamp_ns=i * 66_666_667).depth_mm)
    assert result is not None
    assert result.camera_height_m == pytest.approx(CAMERA_HEIGHT_M, abs=0.01)
    assert math.degrees(result.pitch_rad) == pytest.approx(10.0, abs=0.5)


def test_floor_initialisation_fails_clearly_facing_a_lab_wall() -> None:
    world = load_world("lab")
    T_world_camera = T_world_camera_at(7.55, 3.0, CAMERA_HEIGHT_M, 0.0, math.radians(2.0))
    depth = Renderer(world, INTR, seed=3).render(T_world_camera).depth_mm
    with pytest.raises(FloorNotFoundError) as error:
        estimate_floor(depth, INTR)
    assert "wall" in error.value.reason


@pytest.mark.slow
def test_l_drive_with_balancing_dynamics_matches_the_world() -> None:
    """The sim's L profile (4 m + turn + 3 m) with pitch dynamics, blur noise and a turn in place."""
    from sim.profiles import generate_sequence

    world = dataclasses.replace(load_world("lab"), start_pose=(1.7, 1.7, 0.0))
    mapper = Mapper(MapperConfig())
    for frame, T_map_camera in generate_sequence(world, "l_4m_3m", INTR, seed=2):
        mapper.integrate(frame, T_map_camera)
    classes = classify(mapper.log_odds())
    truth = world.occupancy(mapper.geometry)
    observed = classes != UNKNOWN
    assert (((classes == OCCUPIED) == truth) & observed).sum() / observed.sum() >= 0.95
    assert false_obstacle_sizes(classes, truth).max(initial=0) <= 1
