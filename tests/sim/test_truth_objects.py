"""sim/truth says where the people and the objects placed during the run are, in the map frame.

The real simulator (SimCore) in 'blocked_route', whose start pose (1, 1) is not the world's origin, and
the same room with the start turned, so a wrong frame or a missing rotation shows in the numbers. The
map-frame positions are checked against the world's own map -> world transform (World.T_world_map).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from common.camera import D455_640x480
from sim.actors import Actor
from sim.node import SimCore, truth_to_msg
from sim.world import Box, Cylinder, World, load_world

SMALL = D455_640x480.scaled(160, 120)
DT = 1.0 / 15.0


def world_to_map(world: World, xy: tuple[float, float]) -> np.ndarray:
    """Independently of SimCore: the inverse of the world's map -> world transform, applied to a point."""
    return (np.linalg.inv(world.T_world_map()) @ np.array([xy[0], xy[1], 0.0, 1.0]))[:2]


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


@pytest.fixture(params=[0.0, 35.0], ids=["start facing east", "start turned 35 deg"])
def world(request) -> World:
    w = load_world("blocked_route")
    x, y, _ = w.start_pose
    assert (x, y) != (0.0, 0.0)
    return replace(w, start_pose=(x, y, math.radians(request.param)))


def test_a_person_and_a_spawned_box_are_in_the_truth_where_the_map_has_them(world):
    core = SimCore(world, intrinsics=SMALL, seed=1)
    walker = Actor("walker", ((3.0, 2.0), (3.0, 3.5)), speed_mps=0.5, radius_m=0.3, height_m=1.6)
    crate = Box("new_crate", (4.0, 2.5), (0.6, 0.4), 0.5, 0.1, math.radians(20.0), "cabinet", 7)
    core.add_actor(walker)
    core.add_box(crate)
    for _ in range(15):
        _, truth = core.step((0.0, 0.0), DT, render=False)
    msg = truth_to_msg(truth)
    by_name = {o.name: o for o in msg.objects}
    assert [o.name for o in msg.objects] == ["walker", "new_crate"], "people first, then placed objects"
    person, box = by_name["walker"], by_name["new_crate"]

    assert person.kind == "person"
    walked = walker.position(core.time_s)
    assert walked[1] == pytest.approx(2.5, abs=1e-6), "one second at 0.5 m/s along +y"
    assert [person.pose_map.x_m, person.pose_map.y_m] == pytest.approx(world_to_map(world, walked), abs=1e-9)
    assert (person.radius_m, person.height_m, person.z_min_m, person.pose_map.yaw_rad) == (0.3, 1.6, 0.0, 0.0)
    assert (person.size_x_m, person.size_y_m) == (0.0, 0.0)

    assert box.kind == "box"
    assert [box.pose_map.x_m, box.pose_map.y_m] == pytest.approx(world_to_map(world, crate.centre_xy), abs=1e-9)
    assert box.pose_map.yaw_rad == pytest.approx(wrap(crate.yaw_rad - world.start_pose[2]), abs=1e-9)
    assert (box.size_x_m, box.size_y_m, box.height_m, box.z_min_m, box.radius_m) == (0.6, 0.4, 0.5, 0.1, 0.0)


def test_the_person_moves_in_the_truth_from_step_to_step(world):
    core = SimCore(world, intrinsics=SMALL, seed=1)
    core.add_actor(Actor("walker", ((3.0, 2.0), (6.0, 2.0)), speed_mps=1.0))
    seen = []
    for _ in range(30):
        _, truth = core.step((0.0, 0.0), DT, render=False)
        (person,) = truth_to_msg(truth).objects
        seen.append((core.time_s, person.pose_map.x_m, person.pose_map.y_m))
    for t_s, x, y in seen:
        assert [x, y] == pytest.approx(world_to_map(world, (3.0 + t_s, 2.0)), abs=1e-9)


def test_only_what_changed_is_there_a_moved_box_a_new_cylinder_not_the_rooms_own_objects(world):
    core = SimCore(world, intrinsics=SMALL, seed=1)
    assert world.boxes and world.cylinders and not world.actors
    _, truth = core.step((0.0, 0.0), DT, render=False)
    assert truth.objects == () and len(truth_to_msg(truth).objects) == 0, "the room as it started: nothing"

    core.add_cylinder(Cylinder("post", (6.0, 3.0), 0.15, 1.0, 0.0, "metal", 7))
    core.move_object("crate_n", (5.0, 6.5), yaw_deg=40.0)
    _, truth = core.step((0.0, 0.0), DT, render=False)
    objects = {o.name: o for o in truth_to_msg(truth).objects}
    assert sorted(objects) == ["crate_n", "post"], "the room's other boxes and the bin stay out"
    post, crate = objects["post"], objects["crate_n"]
    assert post.kind == "cylinder" and (post.radius_m, post.height_m) == (0.15, 1.0)
    assert [post.pose_map.x_m, post.pose_map.y_m] == pytest.approx(world_to_map(world, (6.0, 3.0)), abs=1e-9)
    assert crate.kind == "box" and (crate.size_x_m, crate.size_y_m) == (0.6, 0.6)
    assert [crate.pose_map.x_m, crate.pose_map.y_m] == pytest.approx(world_to_map(world, (5.0, 6.5)), abs=1e-9)
    assert crate.pose_map.yaw_rad == pytest.approx(wrap(math.radians(40.0) - world.start_pose[2]), abs=1e-9)

    core.remove_object("post")
    _, truth = core.step((0.0, 0.0), DT, render=False)
    assert [o.name for o in truth.objects] == ["crate_n"], "a removed object is no longer there"


def test_a_world_that_stays_as_it_started_has_the_same_truth_bytes_as_before_objects_existed():
    world = load_world("blocked_route")
    a, b = SimCore(world, intrinsics=SMALL, seed=4), SimCore(world, intrinsics=SMALL, seed=4)
    b.add_actor(Actor("walker", ((3.0, 2.0), (3.0, 3.0)), speed_mps=0.5))
    for _ in range(5):
        _, plain = a.step((0.3, 0.1), DT, render=False)
        _, busy = b.step((0.3, 0.1), DT, render=False)
    plain_msg, busy_msg = truth_to_msg(plain), truth_to_msg(busy)
    assert "objects" not in {f.name for f, _ in plain_msg.ListFields()}
    del busy_msg.objects[:]
    assert busy_msg.SerializeToString() == plain_msg.SerializeToString(), "objects is the only difference"
