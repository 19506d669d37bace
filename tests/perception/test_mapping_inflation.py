"""Inflation for planning: thesis block and radius from a distance transform."""

from __future__ import annotations

import numpy as np
import pytest

from perception.mapping.inflation import inflate, inflate_block, inflate_radius


def test_block_inflation_grows_a_cell_to_five_by_five() -> None:
    occupied = np.zeros((11, 11), bool)
    occupied[5, 5] = True
    blocked = inflate_block(occupied)
    assert blocked.sum() == 25
    assert blocked[3:8, 3:8].all()


def test_radius_inflation_is_round() -> None:
    occupied = np.zeros((21, 21), bool)
    occupied[10, 10] = True
    blocked = inflate_radius(occupied, cell_size_m=0.1, radius_m=0.21)
    assert blocked[10, 8] and blocked[8, 10] and blocked[9, 9]
    assert not blocked[8, 8]  # the corner of the 5x5 block is 0.28 m away
    assert not blocked[10, 7]
    assert blocked.sum() == 13


def test_radius_inflation_keeps_the_robot_radius_off_a_wall() -> None:
    occupied = np.zeros((30, 30), bool)
    occupied[:, 15] = True
    blocked = inflate_radius(occupied, cell_size_m=0.1, radius_m=0.16 + 0.05)
    assert blocked[:, 13:18].all()
    assert not blocked[:, 12].any() and not blocked[:, 18].any()


def test_empty_grid_has_nothing_blocked() -> None:
    assert not inflate(np.zeros((5, 5), bool), 0.1, "radius").any()
    assert not inflate(np.zeros((5, 5), bool), 0.1, "block").any()


def test_unknown_inflation_method_is_rejected() -> None:
    with pytest.raises(ValueError, match="block"):
        inflate(np.zeros((5, 5), bool), 0.1, "disc")
