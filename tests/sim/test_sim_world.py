import math
import textwrap

import numpy as np
import pytest

from common.gridmap import GridGeometry
from sim.collision import footprint_collides
from sim.world import WorldError, list_worlds, load_world


def write(tmp_path, text, name="w.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_six_shipped_worlds_load_with_collision_free_start_and_goals():
    names = list_worlds()
    assert {"empty", "lab", "corridor", "blocked_route", "cluttered", "hall"} <= set(names)
    for name in names:
        world = load_world(name)
        assert world.goals, name
        x, y, _ = world.start_pose
        assert not footprint_collides(world, x, y), f"{name}: start collides"
        for goal, (gx, gy) in world.goals.items():
            assert not footprint_collides(world, gx, gy), f"{name}: goal {goal} collides"


def test_hall_is_20_by_20_m_and_lab_about_8_by_6_m():
    assert load_world("hall").size_xy_m == (20.0, 20.0)
    assert load_world("lab").size_xy_m == (8.0, 6.0)


def test_world_error_names_file_line_column_and_key(tmp_path):
    path = write(tmp_path, """\
        size_m: [6, 6]
        start: {x: 1, y: 1}
        boxes:
          - {name: b, centre: [2, 2], size: [1], height_m: 0.5}
        """)
    with pytest.raises(WorldError) as err:
        load_world(path)
    text = str(err.value)
    assert text.startswith(f"{path}:4:")
    assert "boxes[0].size" in text
    assert "expected a list of 2 positive numbers" in text


def test_unknown_key_suggests_nearest_valid_name(tmp_path):
    path = write(tmp_path, """\
        size_m: [6, 6]
        start: {x: 1, y: 1}
        cylinders:
          - {centre: [2, 2], raduis_m: 0.1, height_m: 0.5}
        """)
    with pytest.raises(WorldError) as err:
        load_world(path)
    assert f"{path}:4:" in str(err.value)
    assert "did you mean 'radius_m'" in str(err.value)


def test_unknown_texture_and_missing_key_are_reported(tmp_path):
    bad_texture = write(tmp_path, """\
        size_m: [6, 6]
        start: {x: 1, y: 1}
        walls:
          - {points: [[0, 0], [6, 0]], texture: woood}
        """, "a.yaml")
    with pytest.raises(WorldError, match=r"walls\[0\].texture.*did you mean 'wood'"):
        load_world(bad_texture)
    missing_start = write(tmp_path, "size_m: [6, 6]\n", "b.yaml")
    with pytest.raises(WorldError, match="missing required key 'start'"):
        load_world(missing_start)


def test_yaml_syntax_error_has_line_and_column(tmp_path):
    path = write(tmp_path, "size_m: [6, 6\nstart: {x: 1}\n")
    with pytest.raises(WorldError) as err:
        load_world(path)
    assert err.value.line >= 1 and err.value.column >= 1
    assert str(err.value).startswith(str(path))


def test_unknown_world_name_suggests_a_shipped_one():
    with pytest.raises(WorldError, match="did you mean 'lab'"):
        load_world("labb")


def test_T_world_map_puts_map_origin_at_start_pose(tmp_path):
    path = write(tmp_path, """\
        size_m: [6, 6]
        start: {x: 2, y: 1, yaw_deg: 90}
        goals: {ahead: [2, 4]}
        """)
    world = load_world(path)
    T = world.T_world_map()
    np.testing.assert_allclose(T @ [1.0, 0.0, 0.0, 1.0], [2.0, 2.0, 0.0, 1.0], atol=1e-12)
    gx, gy = world.goals_map()["ahead"]
    assert gx == pytest.approx(3.0) and gy == pytest.approx(0.0, abs=1e-12)


def test_occupancy_marks_obstacles_in_height_band_only(tmp_path):
    path = write(tmp_path, """\
        size_m: [6, 6]
        start: {x: 1, y: 3}
        boxes:
          - {name: crate, centre: [3.0, 3.0], size: [0.4, 0.4], height_m: 0.5}
          - {name: lamp, centre: [3.0, 1.0], size: [0.4, 0.4], height_m: 0.2, z_min_m: 2.0}
        cylinders:
          - {name: leg, centre: [4.0, 4.0], radius_m: 0.02, height_m: 0.45}
        """)
    world = load_world(path)
    geometry = GridGeometry.centred(8.0, 8.0, 0.1)
    occ = world.occupancy(geometry)
    # map = world shifted by the start (1, 3): crate at map (2, 0), lamp at (2, -2), leg at (3, 1)
    assert occ[geometry.checked_cell(2.0, 0.0)]
    assert occ[geometry.checked_cell(3.0, 1.0)], "a 4 cm leg must still mark its cell"
    assert not occ[geometry.checked_cell(2.0, -2.0)], "a lamp above 1 m is outside the band"
    assert not occ[geometry.checked_cell(0.0, 0.0)]
    crate_cells = occ[geometry.cell_of(np.linspace(1.75, 2.25, 11), np.zeros(11))]
    assert crate_cells.all()
    assert occ.sum() <= 6 * 6 + 4, "only the crate (6 x 6 cells at most) and the leg"


def test_occupancy_of_wall_follows_its_line():
    world = load_world("empty")
    geometry = GridGeometry.centred(10.0, 10.0, 0.1)
    occ = world.occupancy(geometry)
    # East wall x = 6 in the world is x = 5 in the map (start at x = 1).
    ys = np.linspace(-2.5, 2.5, 21)
    assert occ[geometry.cell_of(np.full_like(ys, 5.0 - 0.01), ys)].all() or occ[
        geometry.cell_of(np.full_like(ys, 5.0 + 0.01), ys)].all()
    assert not occ[geometry.cell_of(np.full_like(ys, 4.0), ys)].any()
    assert math.isclose(occ.mean(), occ.sum() / occ.size)
