"""Acceptance of the default backend on the simulator's lab drives.

The default suite runs short 320x240 pieces of each drive; the full sequences at 640x480 are
marked slow (``pytest -m slow tests/slam``).
"""

from __future__ import annotations

import pytest

from common.camera import D455_640x480
from perception.slam.types import TrackingState
from sk8o.commands.slam_eval import evaluate, sim_frames

SMALL = D455_640x480.scaled(320, 240)
PROFILES = ("straight_5m", "l_4m_3m", "circle_2m", "spin_30dps")


@pytest.mark.parametrize("profile", ["straight_5m", "circle_2m", "spin_30dps"])
def test_short_lab_drive_is_tracked_every_frame_within_2_cm(profile):
    frames = sim_frames("lab", profile, width=320, max_frames=40)
    report = evaluate(frames, SMALL)
    assert report.frames_tracked == report.frames == 40
    assert report.ate_rmse_m < 0.02


def test_covered_camera_is_lost_at_once_and_relocalised_when_the_view_returns():
    blank_start_s, blank_s = 1.0, 1.0
    frames = sim_frames("lab", "spin_30dps", width=320, max_frames=50, blank=(blank_start_s, blank_s))
    report = evaluate(frames, SMALL)
    stamps = [f[2] for f in frames]
    first_blank = next(k for k, s in enumerate(stamps) if s >= blank_start_s)
    first_back = next(k for k, s in enumerate(stamps) if s >= blank_start_s + blank_s)
    states = [r.state for r in report.results]
    assert TrackingState.LOST in states[first_blank:first_blank + 2]
    assert all(s is TrackingState.LOST for s in states[first_blank + 2:first_back])
    relocalised = [k for k in range(first_back, len(states)) if states[k] is TrackingState.RELOCALISED]
    assert relocalised and stamps[relocalised[0]] - stamps[first_back] <= 1.0
    assert all(s.has_pose for s in states[relocalised[0]:])
    assert report.ate_rmse_m < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("profile", PROFILES)
def test_full_lab_drive_at_640x480_is_tracked_every_frame_within_2_cm(profile):
    frames = sim_frames("lab", profile, width=640)
    report = evaluate(frames, D455_640x480)
    assert report.frames_tracked == report.frames
    assert report.ate_rmse_m < 0.02


@pytest.mark.slow
def test_lab_circle_closes_its_loop_and_the_end_point_error_drops():
    import numpy as np

    from common.geometry import invert_transform

    frames = sim_frames("lab", "circle_2m", width=640)
    report = evaluate(frames, D455_640x480)
    closures = [k for k, r in enumerate(report.results) if r.loop_closed]
    assert closures
    k = closures[0]
    T0_inv = invert_transform(frames[0][3])

    def error_m(j: int) -> float:
        return float(np.linalg.norm(report.results[j].T_map_camera[:3, 3] - (T0_inv @ frames[j][3])[:3, 3]))

    assert error_m(k) < error_m(k - 1)
    assert error_m(len(frames) - 1) < 0.02


@pytest.mark.slow
def test_full_lab_drive_with_covered_camera_relocalises_within_a_second():
    frames = sim_frames("lab", "l_4m_3m", width=640, blank=(6.0, 1.0))
    report = evaluate(frames, D455_640x480)
    states = [r.state for r in report.results]
    first_blank = next(k for k, f in enumerate(frames) if f[2] >= 6.0)
    first_back = next(k for k, f in enumerate(frames) if f[2] >= 7.0)
    assert TrackingState.LOST in states[first_blank:first_blank + 2]
    assert TrackingState.RELOCALISED in states[first_back:first_back + 15]
