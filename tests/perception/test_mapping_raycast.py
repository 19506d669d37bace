"""Free-space rays: they stop at the first obstacle and agree with a plain Bresenham reference."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from perception.mapping.raycast import bresenham, cast_free, cast_free_reference, select_rays


def test_ray_stops_before_the_first_obstacle() -> None:
    stop = np.zeros((5, 20), bool)
    stop[2, 10] = True
    free = cast_free(stop, np.array([2 * 20 + 18]), (2.5, 0.5))
    assert free[2, :10].all()
    assert not free[2, 10:].any()


def test_end_cell_is_free_unless_it_is_an_obstacle() -> None:
    stop = np.zeros((5, 20), bool)
    free = cast_free(stop, np.array([2 * 20 + 18]), (2.5, 0.5))
    assert free[2, 18] and not free[2, 19]
    stop[2, 18] = True
    assert not cast_free(stop, np.array([2 * 20 + 18]), (2.5, 0.5))[2, 18]


def test_rays_outside_the_array_end_there() -> None:
    stop = np.zeros((10, 10), bool)
    free = cast_free(stop, np.array([0]), (5.5, 5.5))
    assert free[0, 0] and free[5, 5]


def test_bresenham_includes_both_ends_and_is_connected() -> None:
    cells = bresenham(0, 0, 3, 7)
    assert cells[0] == (0, 0) and cells[-1] == (3, 7)
    steps = np.abs(np.diff(np.array(cells), axis=0))
    assert steps.max() == 1


def test_one_ray_per_bearing_keeps_the_furthest_cell() -> None:
    width = 40
    endpoints = np.array([20 * width + c for c in (25, 30, 35)])
    kept = select_rays(endpoints, width, (20.5, 20.5))
    assert kept.tolist() == [20 * width + 35]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_vectorised_free_space_matches_bresenham_reference_in_open_space(seed: int) -> None:
    rng = np.random.default_rng(seed)
    stop = np.zeros((40, 40), bool)
    endpoints = np.flatnonzero(rng.random((40, 40)) < 0.05)
    fast = cast_free(stop, endpoints, (20.5, 20.5))
    slow = cast_free_reference(stop, endpoints, (20.5, 20.5))
    # Every Bresenham cell is free; the sampled rays also free the cells whose corner a line
    # crosses (Bresenham skips those), which always touch a Bresenham cell.
    assert not (slow & ~fast).any()
    extra_r, extra_c = np.nonzero(fast & ~slow)
    padded = np.pad(slow, 1)
    touches = np.zeros(len(extra_r), bool)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            touches |= padded[extra_r + 1 + dr, extra_c + 1 + dc]
    assert touches.all()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), wall_col=st.integers(22, 38))
def test_nothing_behind_a_closed_wall_becomes_free(seed: int, wall_col: int) -> None:
    rng = np.random.default_rng(seed)
    stop = rng.random((40, 40)) < 0.03
    stop[20, 20] = False
    stop[:, wall_col] = True
    endpoints = np.flatnonzero(rng.random((40, 40)) < 0.2)
    free = cast_free(stop, endpoints, (20.5, 20.5))
    assert not (free & stop).any()
    assert not free[:, wall_col:].any()
