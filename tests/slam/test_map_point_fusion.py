"""Map points average the depth of the frames that track against them (OrbTracker + Keyframe)."""

from __future__ import annotations

import numpy as np
import pytest
from slam_synthetic import camera_pose, render, small_intrinsics

from perception.slam.features import sample_depth_m
from perception.slam.orb_tracker import OrbTracker, OrbTrackerConfig

INTRINSICS = small_intrinsics(320, 240)
SIGMA_PER_M2 = 0.005  # the D455's depth noise, as the tracker's default assumes
FRAMES = 25


@pytest.fixture(scope="module")
def still_view():
    """A camera that does not move, and the room's exact depth from it."""
    return render(camera_pose(0.0, 0.0, 0.3), INTRINSICS)


def _noisy(depth_m: np.ndarray, seed: int, scale: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    sigma = SIGMA_PER_M2 * depth_m.astype(np.float64) ** 2
    return (scale * depth_m + rng.normal(0.0, 1.0, depth_m.shape) * sigma).astype(np.float32)


def _point_errors_m(tracker: OrbTracker, exact_depth_m: np.ndarray) -> np.ndarray:
    """Distance of each of the first keyframe's points from where the exact depth puts it."""
    kf = tracker.db.keyframes[0]
    z = sample_depth_m(exact_depth_m, kf.uv_px)
    truth = np.column_stack((tracker._extractor.normalised(kf.uv_px) * z[:, None], z))
    ok = np.isfinite(z)
    return np.linalg.norm(kf.points_kf_m[ok] - truth[ok], axis=1)


def _track_still(config: OrbTrackerConfig, colour, depth, depth_of_frame) -> tuple[OrbTracker, np.ndarray]:
    tracker = OrbTracker(INTRINSICS, config)
    tracker.track(colour, _noisy(depth, 0), 0.0)
    first = _point_errors_m(tracker, depth)
    for k in range(1, FRAMES):
        result = tracker.track(colour, depth_of_frame(k), k / 15.0)
        assert result.state.has_pose, result.reason
    assert len(tracker.db) == 1, "a still camera adds no keyframe"
    return tracker, first


def test_repeated_readings_pull_each_point_towards_the_true_surface(still_view):
    colour, depth = still_view
    tracker, first = _track_still(OrbTrackerConfig(), colour, depth, lambda k: _noisy(depth, k))
    after = _point_errors_m(tracker, depth)
    # 25 independent readings: the mean error should fall by about 1/sqrt(25); ask for a third.
    assert np.sqrt(np.mean(after ** 2)) < np.sqrt(np.mean(first ** 2)) / 3.0
    kf = tracker.db.keyframes[0]
    assert np.all(kf.information >= 1.0 / np.maximum(kf.points_kf_m[:, 2], 0.1) ** 4 * 0.999)


def test_without_fusion_the_points_keep_their_first_reading(still_view):
    colour, depth = still_view
    tracker, first = _track_still(OrbTrackerConfig(fuse_map_points=False), colour, depth,
                                  lambda k: _noisy(depth, k))
    np.testing.assert_array_equal(_point_errors_m(tracker, depth), first)


def test_readings_far_outside_the_depth_noise_are_not_fused(still_view):
    """A frame whose depth is 30 % long (a reflection, a misreading) must not drag the map with it."""
    colour, depth = still_view
    tracker, first = _track_still(OrbTrackerConfig(), colour, depth,
                                  lambda k: _noisy(depth, k, scale=1.3 if k == 1 else 1.0))
    after = _point_errors_m(tracker, depth)
    assert np.sqrt(np.mean(after ** 2)) < np.sqrt(np.mean(first ** 2)) / 3.0


def test_a_new_keyframe_starts_its_shared_points_from_the_fused_map(still_view):
    """After the still frames, a step big enough for a keyframe: the points it shares with the map
    carry the map's information, not one reading's."""
    colour, depth = still_view
    tracker, _ = _track_still(OrbTrackerConfig(), colour, depth, lambda k: _noisy(depth, k))
    T_moved = camera_pose(0.35, 0.0, 0.3)
    moved_colour, moved_depth = render(T_moved, INTRINSICS)
    result = tracker.track(moved_colour, _noisy(moved_depth, 99), FRAMES / 15.0)
    assert result.keyframe_added, result.reason
    new = tracker.db.keyframes[-1]
    one_reading = 1.0 / np.maximum(new.points_kf_m[:, 2], 0.1) ** 4
    inherited = new.information > 1.5 * one_reading
    assert inherited.sum() >= 30, f"only {inherited.sum()} of {inherited.size} points start from the map"
