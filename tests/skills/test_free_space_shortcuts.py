"""The free-space rule's shortcuts (summed-area boxes, path covers, the outright-clear lookup) never change an
answer: every question gets the same FreeAhead with them as the full rule gives cell by cell. And a few
representative answers are pinned, so that a future change to the rule shows here first."""

from __future__ import annotations

import math

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from skills.control import free_space
from skills.control.free_space import FootprintCheck, free_ahead, free_along_motion, free_along_segment
from skills.control.path import Polyline
from skills.planning.costmap import build_costmap
from tests.control.corridor import corridor

GEOMETRY = GridGeometry(0.1, 80, 40, -1.0, -2.0)  # x -1..7, y -2..2
SHORTCUTS = ("_segment_clear", "_stretch_clear", "_arc_clear", "_all_clear")


def _room(seed: int) -> np.ndarray:
    """Seen free inside |y| < 1.5 up to x = 5.5, a few occupied boxes and unseen patches, unknown beyond."""
    rng = np.random.default_rng(seed)
    log_odds = np.zeros(GEOMETRY.shape, dtype=np.float32)
    x, y = GEOMETRY.centre_of(*np.indices(GEOMETRY.shape))
    log_odds[(x < 5.5) & (np.abs(y) < 1.5)] = LOGODDS_MIN
    for _ in range(4):
        cx, cy, w, h = rng.uniform(0.5, 5.0), rng.uniform(-1.4, 1.4), rng.uniform(0.1, 0.4), rng.uniform(0.1, 0.4)
        log_odds[(np.abs(x - cx) < w) & (np.abs(y - cy) < h)] = LOGODDS_MAX if rng.random() < 0.6 else 0.0
    return log_odds


def _questions(seed: int, count: int = 60):
    rng = np.random.default_rng(seed + 100)
    for _ in range(count):
        pts = np.cumsum(rng.uniform(-0.3, 0.9, (6, 2)) * [1.0, 0.6], axis=0) + [rng.uniform(-0.8, 1.0), 0.0]
        path = Polyline(pts)
        s_m = float(rng.uniform(0.0, path.length_m))
        x, y = path.xy_at(s_m)
        pose = (x + rng.normal(0, 0.05), y + rng.normal(0, 0.05), float(rng.uniform(-math.pi, math.pi)))
        speed = float(rng.choice([0.0, rng.uniform(0.01, 0.25), -rng.uniform(0.01, 0.1)]))
        yaw_rate = float(rng.choice([0.0, rng.uniform(-0.5, 0.5), 3e-10 * speed, 5e-9 * speed]))
        end = (x + rng.uniform(-0.6, 0.6), y + rng.uniform(-0.6, 0.6))
        yield path, s_m, pose, speed, yaw_rate, end


def _answers(costmap, questions) -> list:
    out = []
    for path, s_m, pose, speed, yaw_rate, end in questions:
        out.append((free_ahead(costmap, path, s_m, pose[:2]),
                    free_along_motion(costmap, pose, speed, yaw_rate),
                    free_along_segment(costmap, pose[:2], end)))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_every_answer_is_the_full_rules_answer(seed, monkeypatch):
    costmap = build_costmap(_room(seed), GEOMETRY)
    questions = list(_questions(seed))
    fast = _answers(costmap, questions)
    for name in SHORTCUTS:
        monkeypatch.setattr(free_space, name, lambda *args, **kwargs: False)
    full = _answers(build_costmap(_room(seed), GEOMETRY), questions)
    assert fast == full
    # The questions reach both kinds of answer, so both paths through the rule are compared.
    assert any(a.blocked_xy is None for answer in full for a in answer)
    assert any(a.blocked_xy is not None for answer in full for a in answer)


def test_the_shortcuts_answer_the_open_floor():
    """In open space the boxes settle the questions: the full rule is not asked."""
    costmap = build_costmap(_room(0), GEOMETRY)
    calls = []
    original = free_space._footprint_ok
    free_space._footprint_ok = lambda *args: calls.append(args) or original(*args)
    try:
        check = FootprintCheck(costmap, (0.0, -1.0, 0.0))
        line = Polyline(np.array([[0.0, -1.0], [0.3, -1.0]]))
        assert check.along_path(line, 0.0).blocked_xy is None
        assert check.along_motion(0.2, 0.1).blocked_xy is None
        assert check.to_point(np.array([0.3, -1.0])).blocked_xy is None
    finally:
        free_space._footprint_ok = original
    assert calls == []


STRAIGHT = Polyline(np.array([[0.0, 0.0], [5.0, 0.0]]))


def test_pinned_answers():
    """Representative answers of the rule (docs/navigation.md), as it decided them before the shortcuts."""
    open_floor = build_costmap(corridor(GEOMETRY, 6.0), GEOMETRY)
    unseen = build_costmap(corridor(GEOMETRY, 2.0), GEOMETRY)
    wall = build_costmap(corridor(GEOMETRY, 6.0, wall_x_m=3.0), GEOMETRY)
    FreeAhead = free_space.FreeAhead
    assert free_ahead(open_floor, STRAIGHT, 0.0, (0.0, 0.0)) == FreeAhead(3.0)
    assert free_ahead(open_floor, STRAIGHT, 4.0, (4.0, 0.0)) == FreeAhead(1.0)
    assert free_along_segment(open_floor, (0.0, 0.0), (0.3, 0.4)) == FreeAhead(0.5)
    assert free_along_motion(open_floor, (0.0, 0.0, 0.0), 0.25, 0.3) == FreeAhead(0.375)
    assert free_along_motion(unseen, (1.2, 0.3, 0.4), 0.25, -0.2) == FreeAhead(0.375)
    assert free_ahead(unseen, STRAIGHT, 0.0, (0.0, 0.0)) == FreeAhead(1.85, (1.9000000000000001, 0.0), "not seen free")
    assert free_ahead(wall, STRAIGHT, 0.0, (0.0, 0.0)) == FreeAhead(2.6500000000000004, (2.7, 0.0), "occupied")
    assert free_along_motion(wall, (2.5, 0.0, 0.0), 0.2, 0.0) == FreeAhead(0.15000000000000002, (2.7, 0.0), "occupied")
    assert free_along_segment(wall, (2.5, 0.5), (3.2, -0.2)) == FreeAhead(
        0.25000000000000006, (2.7121320343559643, 0.2878679656440357), "occupied")
    assert free_along_segment(open_floor, (6.5, 0.0), (7.5, 0.0)) == FreeAhead(
        0.10000000000000002, (6.65, 0.0), "not seen free")
    # Nearer the wall than the clearance (after a stall): it may go on as long as it gets no nearer.
    assert free_ahead(wall, STRAIGHT, 2.9, (2.9, 0.0)) == FreeAhead(
        0.09999999999999946, (3.0499999999999994, 0.0), "not seen free")
