"""Route geometry and inflation: one way to measure a path, one way to grow obstacles."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from skills.control.path import PathError
from skills.planning import inflate
from skills.planning.route import distance_to_path, remaining_length_m, sample_path

L_PATH = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])


def test_distance_to_an_l_shaped_path_is_exact_per_segment():
    assert distance_to_path((1.0, 0.3, 0.0), L_PATH) == pytest.approx(0.3)
    assert distance_to_path((2.4, 0.5), L_PATH) == pytest.approx(0.4)
    assert distance_to_path((3.0, 2.0), L_PATH) == pytest.approx(np.hypot(1.0, 1.0))
    assert distance_to_path((4.0, 5.0), [[1.0, 1.0]]) == pytest.approx(5.0)


def test_remaining_length_counts_from_the_nearest_point_to_the_end():
    assert remaining_length_m((0.5, -0.2, 0.0), L_PATH) == pytest.approx(2.5)
    assert remaining_length_m((2.3, 0.6), L_PATH) == pytest.approx(0.4)
    assert remaining_length_m((-1.0, 0.0), L_PATH) == pytest.approx(3.0)


def test_a_non_finite_pose_is_refused_not_measured_as_nan():
    with pytest.raises(PathError, match="non-finite"):
        distance_to_path((float("nan"), 0.0), L_PATH)


def test_samples_are_evenly_spaced_along_the_path_and_end_on_its_last_vertex():
    pts = sample_path(L_PATH, 0.25)
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert len(pts) == 13 and np.allclose(steps, 0.25) and np.allclose(pts[-1], [2.0, 1.0])


@pytest.mark.parametrize("radius", [1, 2, 2.6, 3.4])
def test_disc_inflation_is_every_cell_within_the_radius_of_an_occupied_cell(radius):
    rng = np.random.default_rng(7)
    occupied = rng.random((40, 50)) > 0.985
    expected = ndimage.distance_transform_edt(~occupied) <= radius + 1e-9
    assert np.array_equal(inflate(occupied, radius, "disc"), expected)


def test_square_inflation_is_the_thesis_block():
    occupied = np.zeros((9, 9), dtype=bool)
    occupied[4, 4] = True
    out = inflate(occupied, 2, "square")
    assert out.sum() == 25 and out[2:7, 2:7].all()
