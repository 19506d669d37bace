"""A world that changes during a run: people walking (actors), objects added, moved and removed.

Everything runs the real simulator (SimCore: dynamics, contacts, renderer) at 160x120 or 320x240.
The robot starts in the 'empty' room at (1, 3) facing east (+x), so a thing at world (x, 3) is
straight ahead, x - 1 m away; the east wall is 5 m ahead.
"""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from common.camera import D455_640x480
from common.gridmap import FREE, OCCUPIED, GridGeometry, classify
from perception.pipeline import PerceptionPipeline
from sim.actors import Actor
from sim.collision import nearest_obstacle
from sim.node import SimCore
from sim.render import Renderer
from sim.world import Box, Cylinder, WorldError, load_world

SMALL = D455_640x480.scaled(160, 120)
QVGA = D455_640x480.scaled(320, 240)
DT = 1.0 / 15.0


def core_in(world_name: str = "empty", intrinsics=SMALL) -> SimCore:
    return SimCore(load_world(world_name), intrinsics=intrinsics, seed=3)


def ahead_pixel(core: SimCore) -> tuple[int, int]:
    """(row, col) of a pixel looking straight ahead and slightly up: over the floor to the far wall."""
    return core.intrinsics.height // 3, core.intrinsics.width // 2


def ahead_depth_m(core: SimCore) -> float:
    """Noise-free depth at ``ahead_pixel`` for the current pose and world."""
    core.render()  # brings the renderer up to the current world and time
    row, col = ahead_pixel(core)
    return float(core.renderer.true_depth_m(core.dynamics.T_world_camera())[row, col])


def expected_depth_m(core: SimCore, surface_x_m: float) -> float:
    """z-depth at ``ahead_pixel`` where its ray meets the vertical plane x = surface_x_m (the robot faces +x)."""
    T = core.dynamics.T_world_camera()
    row, col = ahead_pixel(core)
    intr = core.intrinsics
    ray = T[:3, :3] @ np.array([(col - intr.cx) / intr.fx, (row - intr.cy) / intr.fy, 1.0])
    return float((surface_x_m - T[0, 3]) / ray[0])


def box(name: str, x: float, y: float, size: float = 0.5, height: float = 0.8) -> Box:
    return Box(name, (x, y), (size, size), height, 0.0, 0.0, "wood", 1)


# --- Actor --------------------------------------------------------------------------------------------


def test_once_stands_before_start_walks_at_constant_speed_and_stops_at_the_end():
    a = Actor("alice", ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0)), speed_mps=0.5, start_s=4.0)
    assert a.position(0.0) == (0.0, 0.0) and a.position(4.0) == (0.0, 0.0)
    assert a.position(5.0) == pytest.approx((0.5, 0.0))
    assert a.position(8.0) == pytest.approx((2.0, 0.0)), "at the corner after 2 m"
    assert a.position(9.0) == pytest.approx((2.0, 0.5))
    assert a.position(10.0) == pytest.approx((2.0, 1.0)) and a.position(100.0) == pytest.approx((2.0, 1.0))
    assert a.path_length_m == pytest.approx(3.0) and a.walk_end_s == pytest.approx(10.0)


def test_loop_walks_back_to_the_first_waypoint_and_around_again():
    a = Actor("bob", ((0.0, 0.0), (3.0, 0.0), (3.0, 4.0)), speed_mps=1.0, mode="loop")
    assert a.path_length_m == pytest.approx(12.0), "3 + 4 + the 5 m back to the start"
    assert a.position(3.0) == pytest.approx((3.0, 0.0))
    assert a.position(9.5) == pytest.approx((1.5, 2.0)), "half way back along the diagonal"
    assert a.position(12.0) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert a.position(13.0) == pytest.approx(a.position(1.0))
    assert a.walk_end_s == math.inf


def test_back_and_forth_turns_at_either_end():
    a = Actor("carol", ((0.0, 0.0), (2.0, 0.0)), speed_mps=1.0, mode="back_and_forth", start_s=1.0)
    times = [1.0, 2.0, 3.0, 4.0, 5.0, 5.5, 7.0]
    xs = [a.position(t)[0] for t in times]
    assert xs == pytest.approx([0.0, 1.0, 2.0, 1.0, 0.0, 0.5, 2.0])
    assert a.positions(times) == pytest.approx(np.array([[x, 0.0] for x in xs]))


def test_an_actor_standing_still_stays_put():
    a = Actor("dave", ((1.0, 2.0), (4.0, 2.0)), speed_mps=1.0, mode="loop").standing_at((0.5, 0.5))
    assert a.position(0.0) == a.position(1e6) == (0.5, 0.5)
    assert a.path_length_m == 0.0


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(waypoints=((0, 0),)), "waypoints must be at least 2 points"),
    (dict(waypoints=((0, 0), (1, math.nan))), "waypoint 1 must be 2 finite numbers"),
    (dict(waypoints=((0, 0), (1, 2, 3))), "waypoint 1 must be 2 finite numbers"),
    (dict(speed_mps=0.0), "speed_mps must be a number > 0, got 0.0"),
    (dict(radius_m=-0.1), "radius_m must be a number > 0"),
    (dict(height_m=True), "height_m must be a number > 0"),
    (dict(start_s=-1.0), "start_s must be a sim time >= 0 s"),
    (dict(mode="pingpong"), "mode must be one of once, loop, back_and_forth, got 'pingpong'"),
    (dict(texture="skin"), "texture must be one of"),
    (dict(name=""), "an actor needs a non-empty name"),
])
def test_invalid_actors_say_what_is_wrong(kwargs, message):
    args = dict(name="eve", waypoints=((0.0, 0.0), (1.0, 0.0)), speed_mps=1.0) | kwargs
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Actor(**args)


def test_actors_compare_and_hash_by_value():
    a = Actor("fay", [(0, 0), (1, 1)], 1)
    assert a == Actor("fay", ((0.0, 0.0), (1.0, 1.0)), 1.0) and hash(a) == hash(Actor("fay", ((0, 0), (1, 1)), 1.0))
    assert a.waypoints == ((0.0, 0.0), (1.0, 1.0)) and isinstance(a.speed_mps, float)


# --- rendering and ground truth -----------------------------------------------------------------------


def test_an_actor_ahead_shows_in_true_depth_rendered_depth_and_colour():
    core, plain = core_in(intrinsics=QVGA), core_in(intrinsics=QVGA)  # the same robot, the same noise
    core.add_actor(Actor("alice", ((3.0, 3.0), (3.0, 3.0)), speed_mps=1.0))
    frame, truth = core.step((0.0, 0.0), DT)
    plain_frame, _ = plain.step((0.0, 0.0), DT)
    expected = expected_depth_m(core, 3.0 - 0.25)  # the front of her 0.25 m radius body
    assert ahead_depth_m(core) == pytest.approx(expected, abs=1e-3)
    row, col = ahead_pixel(core)
    patch = frame.depth_mm[row - 4:row + 5, col - 2:col + 3].astype(float) / 1000.0
    assert np.median(patch[patch > 0]) == pytest.approx(expected, abs=0.03)
    seen = core.renderer.visible_surfaces(truth.T_world_camera)
    assert seen["alice"] > 2000
    changed = (frame.colour.astype(int) - plain_frame.colour.astype(int)).any(axis=2)
    assert changed.sum() >= 0.9 * seen["alice"], "her pixels are drawn in her colours"
    assert not changed[:, :20].any() and not changed[:, -20:].any(), "the rest of the view is as before"
    near_her = nearest_obstacle(core.world, 2.5, 3.0, t_s=core.time_s)
    assert (near_her.label, near_her.clearance_m) == ("person 'alice'", pytest.approx(0.25))


def test_a_walking_actor_moves_between_steps():
    # Walking south (-y) across the view: from the robot facing east that is left to right in the image.
    core = core_in()
    core.add_actor(Actor("bob", ((3.0, 4.0), (3.0, 2.0)), speed_mps=1.0))
    columns = []
    for _ in range(20):
        frame, truth = core.step((0.0, 0.0), DT)
        upper = frame.depth_mm[:SMALL.height // 3]  # above the horizon: walls at 5 m, and him
        near = (upper > 0) & (upper < 3000)
        if near.any():
            columns.append(float(np.nonzero(near)[1].mean()))
    assert len(columns) >= 15
    assert all(b > a for a, b in zip(columns[:-1], columns[1:], strict=True)), "left to right, every step"
    assert core.world.actors[0].position(core.time_s) == pytest.approx((3.0, 4.0 - 20 * DT))


def test_actor_is_drawn_where_it_is_at_the_steps_time():
    core = core_in()
    core.add_actor(Actor("carol", ((2.0, 4.5), (2.0, 1.5)), speed_mps=1.5, start_s=0.5))
    for _ in range(12):
        core.step((0.0, 0.0), DT)
    t = core.time_s
    assert t == pytest.approx(12 * DT)
    assert core.renderer.t_s == t
    x, y = core.world.actors[0].position(t)
    fresh = Renderer(core.world, SMALL, seed=3, t_s=t)  # a new renderer with her placed at that time
    T = core.dynamics.T_world_camera()
    assert np.array_equal(core.renderer.true_depth_m(T), fresh.true_depth_m(T))
    assert nearest_obstacle(core.world, 2.0, 3.0, t_s=t).clearance_m == pytest.approx(abs(y - 3.0) - 0.25)
    assert x == 2.0 and y == pytest.approx(4.5 - 1.5 * (t - 0.5))


def test_moving_only_actors_and_cylinders_takes_the_fast_path_and_renders_as_a_new_renderer_would():
    core = core_in("lab", QVGA)
    core.add_actor(Actor("dave", ((2.6, 3.8), (2.6, 2.2)), speed_mps=0.8, mode="back_and_forth"))
    core.add_actor(Actor("erin", ((2.0, 2.0), (3.0, 4.0)), speed_mps=0.6, mode="loop", radius_m=0.2, height_m=0.4))
    core.step((0.0, 0.3), DT)
    renderer = core.renderer
    for k in range(6):
        core.step((0.1, 0.3), DT)
        assert renderer.set_world(core.world, core.time_s + 0.3 * k), "only centres moved"
        T = core.dynamics.T_world_camera()
        fresh = Renderer(core.world, QVGA, seed=3, t_s=core.time_s + 0.3 * k)
        a, b = renderer.render(T, stamp_ns=k), fresh.render(T, stamp_ns=k)
        assert np.array_equal(a.colour, b.colour) and np.array_equal(a.depth_mm, b.depth_mm)
    core.move_object("stool_1", (2.5, 2.4))
    assert renderer.set_world(core.world), "a cylinder moved: still the fast path"
    core.add_box(box("crate2", 3.0, 2.0))
    assert not renderer.set_world(core.world), "a new object: rebuilt"
    T = core.dynamics.T_world_camera()
    assert np.array_equal(renderer.true_depth_m(T), Renderer(core.world, QVGA, seed=3, t_s=renderer.t_s)
                          .true_depth_m(T))


def test_an_unchanged_world_renders_exactly_as_before_an_update():
    world = load_world("lab")
    renderer, reference = Renderer(world, SMALL, seed=2), Renderer(world, SMALL, seed=2)
    T = SimCore(world, intrinsics=SMALL).dynamics.T_world_camera()
    renderer.set_world(world, 5.0)
    a, b = renderer.render(T, stamp_ns=9), reference.render(T, stamp_ns=9)
    assert np.array_equal(a.colour, b.colour) and np.array_equal(a.depth_mm, b.depth_mm)


def test_occupancy_holds_actors_where_they_are_at_the_time_asked():
    core = core_in()
    core.add_actor(Actor("fay", ((3.0, 3.0), (3.0, 1.0)), speed_mps=1.0))
    grid = GridGeometry.centred(10.0, 10.0, 0.1)
    at_start = core.world.occupancy(grid, t_s=0.0)
    later = core.world.occupancy(grid, t_s=2.0)
    rows, cols = grid.cell_of(np.array([2.0, 2.0]), np.array([0.0, -2.0]))  # map = world - (1, 3)
    assert at_start[rows[0], cols[0]] and not at_start[rows[1], cols[1]]
    assert later[rows[1], cols[1]] and not later[rows[0], cols[0]]
    assert not load_world("empty").occupancy(grid)[rows[0], cols[0]]


# --- contacts -----------------------------------------------------------------------------------------


def test_driving_into_a_standing_actor_is_a_contact_with_that_person():
    core = core_in()
    core.add_actor(Actor("alice", ((2.0, 3.0), (2.0, 3.0)), speed_mps=1.0))
    labels = set()
    for _ in range(90):
        _, truth = core.step((0.3, 0.0), DT, render=False)
        labels.add(truth.contact_obstacle)
    assert core.contacts == 1 and truth.contacts == 1 and truth.in_collision
    assert labels == {"", "person 'alice'"}
    assert nearest_obstacle(core.world, *truth.robot_world[:2], t_s=core.time_s).kind == "person"
    assert truth.robot_world[0] == pytest.approx(2.0 - 0.25 - 0.16, abs=0.03), "stopped at her"
    assert truth.robot_world[0] < 2.0 - 0.25 - 0.16, "never inside her footprint"


def test_an_actor_walking_into_the_standing_robot_is_one_contact_and_does_not_push_it():
    core = core_in()
    core.add_actor(Actor("bob", ((1.0, 5.0), (1.0, 1.0)), speed_mps=1.0))  # straight through the robot
    in_contact = []
    for _ in range(75):
        _, truth = core.step((0.0, 0.0), DT, render=False)
        in_contact.append(truth.in_collision)
    assert core.contacts == 1, "one onset while he walks through"
    onset = in_contact.index(True)
    assert onset * DT == pytest.approx((2.0 - 0.41) / 1.0, abs=DT + 1e-9), "when his footprint reaches the robot's"
    assert not in_contact[-1], "over once he has passed"
    assert truth.robot_world[:2] == pytest.approx((1.0, 3.0), abs=1e-3)


def test_a_robot_overlapped_by_a_person_may_back_away_but_not_push_in():
    core = core_in()
    core.add_actor(Actor("carol", ((1.3, 3.0), (1.3, 3.0)), speed_mps=1.0))  # 0.3 m ahead, overlapping
    for _ in range(10):
        _, truth = core.step((0.3, 0.0), DT, render=False)
    assert core.contacts == 1 and truth.contact_obstacle == "person 'carol'"
    assert truth.robot_world[0] == pytest.approx(1.0, abs=1e-6), "forward: blocked"
    for _ in range(40):
        _, truth = core.step((-0.3, 0.0), DT, render=False)
    assert truth.robot_world[0] < 1.3 - 0.41 - 0.02 and not truth.in_collision
    assert core.contacts == 1


# --- objects added, moved and removed mid-run ---------------------------------------------------------


def test_a_box_added_mid_run_appears_in_depth_and_stops_the_robot():
    core = core_in()
    core.step((0.0, 0.0), DT)
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, 6.0), abs=1e-3)
    core.add_box(box("crate", 1.9, 3.0))
    assert "crate" in core.object_names()
    frame, truth = core.step((0.0, 0.0), DT)
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, 1.65), abs=1e-3)
    row, col = ahead_pixel(core)
    assert np.median(frame.depth_mm[row - 3:row + 4, col - 3:col + 4]) == pytest.approx(
        expected_depth_m(core, 1.65) * 1000, abs=30)
    assert truth.min_clearance_m == pytest.approx(0.65 - 0.16, abs=1e-6), "nearer than the wall behind"

    for _ in range(90):
        _, truth = core.step((0.3, 0.0), DT, render=False)
    assert core.contacts == 1 and truth.contact_obstacle == "box 'crate'"


def test_an_added_cylinder_is_seen_and_touched():
    core = core_in()
    core.add_cylinder(Cylinder("pillar", (2.0, 3.0), 0.2, 2.0, 0.0, "metal", 4))
    core.step((0.0, 0.0), DT)
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, 1.8), abs=1e-3)
    for _ in range(60):
        _, truth = core.step((0.3, 0.0), DT, render=False)
    assert truth.contact_obstacle == "cylinder 'pillar'"


def test_removing_an_object_makes_it_vanish_from_depth_and_contacts():
    core = core_in("lab")
    core.step((0.0, 0.0), DT)
    island = expected_depth_m(core, 4.4 - 0.7)  # the lab's desk island, straight ahead
    assert ahead_depth_m(core) == pytest.approx(island, abs=1e-3)
    core.remove_object("island")
    core.remove_object("monitor")
    assert "island" not in core.object_names() and "monitor" not in core.object_names()
    assert ahead_depth_m(core) > island + 3.0, "the whiteboard wall far behind shows instead"
    assert nearest_obstacle(core.world, 3.7, 3.0).name != "island"
    core.remove_object("east")  # walls too
    assert ahead_depth_m(core) == math.inf, "nothing left ahead to hit"


def test_moving_objects_moves_what_is_seen_and_touched():
    core = core_in()
    core.add_box(box("crate", 4.0, 3.0))
    core.add_cylinder(Cylinder("bin", (1.0, 1.0), 0.2, 0.5, 0.0, "metal", 4))
    core.add_actor(Actor("dave", ((1.0, 5.0), (5.0, 5.0)), speed_mps=1.0, mode="loop"))
    core.step((0.0, 0.0), DT)
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, 3.75), abs=1e-3)
    core.move_object("crate", (3.0, 3.0), yaw_deg=45.0)
    core.step((0.0, 0.0), DT)
    corner_x = 3.0 - 0.25 * math.sqrt(2.0)  # turned 45 degrees, its corner points at the robot
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, corner_x), abs=0.01)
    assert core.world.boxes[0].yaw_rad == pytest.approx(math.pi / 4)
    core.move_object("crate", (5.0, 1.0))
    core.move_object("bin", (2.2, 3.0))
    core.step((0.0, 0.0), DT)
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, 2.0), abs=1e-3)
    assert core.world.boxes[0].yaw_rad == pytest.approx(math.pi / 4), "a move without yaw keeps the turn"
    core.move_object("dave", (2.0, 3.0), yaw_deg=90.0)  # stops walking; yaw means nothing for a person
    _, truth = core.step((0.0, 0.0), DT)
    assert ahead_depth_m(core) == pytest.approx(expected_depth_m(core, 1.75), abs=1e-3)
    for _ in range(30):
        _, truth = core.step((0.0, 0.0), DT, render=False)
    assert core.world.actors[0].position(core.time_s) == (2.0, 3.0), "he stays where he was put"
    assert truth.min_clearance_m == pytest.approx(1.0 - 0.25 - 0.16, abs=1e-6)


def test_unknown_names_and_taken_names_are_clear_errors():
    core = core_in("lab")
    with pytest.raises(KeyError) as info:
        core.remove_object("crat")
    assert str(info.value).startswith("no object named 'crat' in world 'lab'; did you mean 'crate'? (objects: south,")
    with pytest.raises(KeyError, match="no object named 'nobody'"):
        core.move_object("nobody", (1.0, 1.0))
    with pytest.raises(ValueError, match="cannot add box 'crate': world 'lab' already has a box of that name"):
        core.add_box(box("crate", 1.0, 1.0))
    with pytest.raises(ValueError, match="cannot add actor 'bin': world 'lab' already has a cylinder"):
        core.add_actor(Actor("bin", ((1, 1), (2, 2)), 1.0))
    with pytest.raises(ValueError, match="wall 'south' cannot be moved"):
        core.move_object("south", (1.0, 1.0))
    with pytest.raises(ValueError, match=r"new position of box 'crate' must be 2 numbers \(x, y\)"):
        core.move_object("crate", (1.0,))
    with pytest.raises(ValueError, match="box 'lid': texture must be one of"):
        core.add_box(Box("lid", (1.0, 1.0), (0.5, 0.5), 0.1, 0.0, 0.0, "wod", 1))
    with pytest.raises(TypeError, match="add_actor needs a sim.actors.Actor"):
        core.add_actor(box("crate3", 1.0, 1.0))  # type: ignore[arg-type]


# --- world files --------------------------------------------------------------------------------------


def world_file(tmp_path, actors: str):
    path = tmp_path / "people.yaml"
    path.write_text(textwrap.dedent("""\
        size_m: [6, 6]
        start: {x: 1, y: 3}
        walls:
          - {name: outer, points: [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]}
        """) + textwrap.dedent(actors))
    return path


def test_world_files_declare_actors(tmp_path):
    world = load_world(world_file(tmp_path, """\
        actors:
          - {name: alice, path: [[2, 1], [2, 5]], speed_mps: 0.8, start_s: 2, mode: back_and_forth}
          - {path: [[4, 4], [5, 4], [5, 5]], speed_mps: 1.2, radius_m: 0.3, height_m: 1.5}
        """))
    alice, other = world.actors
    assert alice == Actor("alice", ((2.0, 1.0), (2.0, 5.0)), 0.8, start_s=2.0, mode="back_and_forth")
    assert other.name == "actor1" and other.radius_m == 0.3 and other.mode == "once"
    assert SimCore(world, intrinsics=SMALL).object_names() == ("outer", "alice", "actor1")


@pytest.mark.parametrize(("actors", "message"), [
    ("actors:\n  - {name: a, path: [[1, 1]], speed_mps: 1}\n",
     "people.yaml:6:15: actors[0].path: expected a list of at least 2 points [x, y], got [[1, 1]]"),
    ("actors:\n  - {name: a, path: [[1, 1], [2, x]], speed_mps: 1}\n",
     "people.yaml:6:30: actors[0].path[1]: expected a list of 2 numbers [x, y], got [2, 'x']"),
    ("actors:\n  - {name: a, path: [[1, 1], [2, 2]], speed_mps: 0}\n",
     "people.yaml:6:39: actors[0].speed_mps: expected a number > 0.0, got 0.0"),
    ("actors:\n  - {name: a, path: [[1, 1], [2, 2]]}\n",
     "actors[0]: missing required key 'speed_mps'"),
    ("actors:\n  - {name: a, path: [[1, 1], [2, 2]], speed_mps: 1, mode: loops}\n",
     "actors[0].mode: expected one of once, loop, back_and_forth, got 'loops'; did you mean 'loop'?"),
    ("actors:\n  - {name: outer, path: [[1, 1], [2, 2]], speed_mps: 1}\n",
     "people.yaml:6:6: actors[0].name: expected a name no other object has, 'outer' is a wall's"),
    ("actors:\n  - {name: a, path: [[1, 1], [2, 2]], speed: 1}\n",
     "actors[0].speed: unknown key, expected one of name, path, speed_mps"),
])
def test_actor_mistakes_in_world_files_are_positioned(tmp_path, actors, message):
    with pytest.raises(WorldError) as info:
        load_world(world_file(tmp_path, actors))
    assert message in str(info.value)


# --- mapping --------------------------------------------------------------------------------------------


def test_cells_a_person_stood_in_are_cleared_once_they_walk_away():
    # The perception pipeline (ground-truth poses) maps the lab while a person stands 1.5 m ahead of the
    # robot for 3 s, then walks out of the view to the south; the robot keeps looking.
    core = core_in("lab", QVGA)
    core.add_actor(Actor("alice", ((2.5, 3.0), (2.5, 1.2)), speed_mps=1.0, start_s=3.0))
    pipeline = PerceptionPipeline("truth")
    grid = pipeline.core.mapper

    def classes_at_her(t_s: float) -> np.ndarray:
        occupied = core.world.occupancy(grid.geometry, t_s=t_s) & ~load_world("lab").occupancy(grid.geometry)
        return classify(grid.log_odds())[occupied]

    for _ in range(40):
        frame, truth = core.step((0.0, 0.0), DT)
        pipeline.process(frame, truth.T_map_camera)
    standing = classes_at_her(core.time_s)
    assert (standing == OCCUPIED).sum() >= 3, "her front half is mapped"
    seen_occupied = classify(grid.log_odds()) == OCCUPIED
    for _ in range(45):
        frame, truth = core.step((0.0, 0.0), DT)
        pipeline.process(frame, truth.T_map_camera)
    assert core.world.actors[0].position(core.time_s) == pytest.approx((2.5, 1.2)), "gone (out of the view)"
    now = classify(grid.log_odds())
    where_she_was = seen_occupied & core.world.occupancy(grid.geometry, t_s=2.0) & ~load_world("lab").occupancy(
        grid.geometry)
    assert where_she_was.sum() >= 3
    assert (now[where_she_was] == FREE).all(), "log-odds misses cleared every cell she stood in"
