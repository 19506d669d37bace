"""Polyline queries behind the follower: projection windows and circle exits."""

import numpy as np
import pytest

from skills.control import PathError, Polyline

U_TURN = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 0.4], [0.0, 0.4]])


def test_projection_inside_a_window_ignores_a_nearer_later_leg():
    line = Polyline(U_TURN)
    here = np.array([1.0, 0.25])  # nearer the return leg (y = 0.4) than the outbound one
    assert line.project(here).s_m > 3.0
    near = line.project(here, 0.0, 2.0)
    assert near.s_m == pytest.approx(1.0)
    assert near.cross_track_m == pytest.approx(0.25)  # left of the outbound leg


def test_exit_point_is_where_the_path_leaves_the_circle_after_progress():
    line = Polyline(U_TURN)
    s, xy = line.exit_point(np.array([1.0, 0.0]), 0.5, 1.0)
    assert s == pytest.approx(1.5) and xy == pytest.approx([1.5, 0.0])


def test_point_at_clamps_to_the_ends():
    line = Polyline(U_TURN)
    assert line.point_at(-1.0) == pytest.approx([0.0, 0.0])
    assert line.point_at(100.0) == pytest.approx([0.0, 0.4])
    assert line.length_m == pytest.approx(6.4)


def test_duplicate_points_are_dropped_and_bad_paths_rejected():
    line = Polyline(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]))
    assert len(line.points) == 2
    with pytest.raises(PathError):
        Polyline(np.array([[0.0, np.nan], [1.0, 0.0]]))
