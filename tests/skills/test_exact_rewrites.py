"""Float and cached rewrites of per-tick maths give exactly what the numpy forms they replace give.

A rerun compares every command bit for bit, so "the same to rounding" is not enough: each rewrite is
checked against the numpy form it replaced, on many inputs.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from skills.context import _encode, _jsonable
from skills.control.motion import MotionMemory
from skills.control.path import Polyline
from skills.planning.route import StrayCheck, distance_to_path


class _NumpyTrail:
    """The motion memory's trail as it was worked out with whole-trail numpy passes."""

    def __init__(self, trail_length_m: float = 3.0, spacing_m: float = 0.05) -> None:
        self.trail: list[tuple[float, float]] = []
        self.trail_length_m, self.spacing_m = trail_length_m, spacing_m

    def add(self, x: float, y: float) -> None:
        trail = self.trail
        if trail:
            pts = np.asarray(trail)
            d = np.hypot(pts[:, 0] - x, pts[:, 1] - y)
            near = np.flatnonzero(d < self.spacing_m)
            if len(near) and near[0] < len(trail) - 1:
                del trail[near[0] + 1:]
                return
            if d[-1] < self.spacing_m:
                return
        trail.append((x, y))
        lengths = np.hypot(*np.diff(np.asarray(trail), axis=0).T) if len(trail) > 1 else np.zeros(0)
        while len(trail) > 2 and lengths.sum() > self.trail_length_m:
            trail.pop(0)
            lengths = lengths[1:]


@pytest.mark.parametrize("seed", range(4))
def test_the_trail_is_the_one_whole_trail_numpy_passes_make(seed):
    rng = np.random.default_rng(seed)
    memory, reference = MotionMemory(), _NumpyTrail()
    x, y, heading = 0.0, 0.0, 0.0
    for step in range(3000):
        if step % 400 < 60:  # now and then back along the way it came: the trail is retraced
            heading += math.pi / 60
        heading += rng.normal(0.0, 0.05)
        ds = rng.choice([0.0, 0.017, 0.05, rng.uniform(0.0, 0.1)])
        x, y = x + ds * math.cos(heading), y + ds * math.sin(heading)
        if step % 97 == 0 and memory.trail_xy().size:  # exactly the spacing from the newest point
            px, py = memory.trail_xy()[-1]
            x, y = px + 0.05, py
        memory.observe(step * 66_666_667, (x, y, heading), True, None)
        reference.add(x, y)
        assert memory.trail_xy().tolist() == [list(p) for p in reference.trail], f"step {step}"


def test_a_point_on_the_path_is_numpys_start_plus_delta_times_t():
    rng = np.random.default_rng(1)
    line = Polyline(np.cumsum(rng.uniform(-1.0, 1.0, (30, 2)), axis=0))
    for s_m in [*rng.uniform(-1.0, line.length_m + 1.0, 2000), 0.0, line.length_m, *line.s_start]:
        s = min(max(s_m, 0.0), line.length_m)
        k = min(max(int(np.searchsorted(line.s_start, s, side="right")) - 1, 0), len(line.s_start) - 1)
        expected = line.starts[k] + line.deltas[k] * ((s - line.s_start[k]) / line.seg_len[k])
        assert line.xy_at(float(s_m)) == (expected[0], expected[1])
        assert line.point_at(float(s_m)).tolist() == expected.tolist()


@pytest.mark.parametrize("seed", range(3))
def test_the_stray_check_answers_as_the_whole_path_projection_does(seed):
    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.uniform(-0.5, 1.0, (25, 2)), axis=0)
    check, line = StrayCheck(Polyline(path)), Polyline(path)
    x, y = path[0]
    for _ in range(3000):
        x, y = x + rng.normal(0.0, 0.08), y + rng.normal(0.0, 0.08)
        if rng.random() < 0.02:  # a jump along or away from the path
            x, y = path[rng.integers(len(path))] + rng.normal(0.0, 0.6, 2)
        limit = float(rng.choice([0.5, distance_to_path((x, y), line)]))  # the limit itself, too
        assert check.beyond((x, y, 0.0), limit) == (distance_to_path((x, y), line) > limit)


def test_a_blackboard_value_is_recorded_as_the_json_encoder_writes_it():
    rng = np.random.default_rng(2)
    values = [0.0, -0.0, 1.0, 1e-5, -4.9999e-5, 5e-5, 0.00015, 2.5e-4, 1e300, math.inf, -math.inf, math.nan,
              *rng.uniform(-10.0, 10.0, 3000).tolist(), *np.round(rng.uniform(-10.0, 10.0, 3000), 3).tolist()]
    values += [(a, b) for a, b in zip(values[::2], values[1::2], strict=False)]
    values += [True, 3, "text", None, [1.0, 2.0], (1, 2.0), (1.0,), np.float64(0.1), {"a": 1.5}]
    for value in values:
        assert _encode(value) == json.dumps(_jsonable(value), sort_keys=True), repr(value)
