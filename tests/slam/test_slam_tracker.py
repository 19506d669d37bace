"""The default ORB tracker and SlamCore on a ray-cast textured room (no simulator needed)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from slam_synthetic import arc_poses, render, small_intrinsics, straight_poses

from common.camera import RgbdFrame
from common.geometry import invert_transform
from perception.slam import SlamCore, SlamInputError, TrackingState, make_tracker
from perception.slam.orb_tracker import OrbTracker, OrbTrackerConfig
from perception.slam.types import SlamBackendUnavailable, Tracker

INTRINSICS = small_intrinsics(320, 240)


@pytest.fixture(scope="module")
def straight_frames():
    poses = straight_poses(12, step_m=0.03)
    return poses, [render(T, INTRINSICS) for T in poses]


@pytest.fixture(scope="module")
def loop_frames():
    """A 1 m radius circle in 10 degree steps that ends where it started."""
    poses = arc_poses(37, radius_m=1.0, step_rad=math.radians(10.0))
    return poses, [render(T, INTRINSICS, supersample=False) for T in poses]


def _relative(poses: list[np.ndarray], k: int) -> np.ndarray:
    return invert_transform(poses[0]) @ poses[k]


def test_orb_tracker_is_a_tracker_and_starts_its_map_at_identity(straight_frames):
    poses, frames = straight_frames
    tracker = OrbTracker(INTRINSICS)
    assert isinstance(tracker, Tracker)
    first = tracker.track(*frames[0], 0.0)
    assert first.state is TrackingState.OK
    np.testing.assert_allclose(first.T_map_camera, np.eye(4))
    assert first.keyframe_added and first.quality.inliers > 500


def test_straight_drive_is_tracked_every_frame_within_3_cm(straight_frames):
    poses, frames = straight_frames
    tracker = OrbTracker(INTRINSICS)
    for k, (colour, depth) in enumerate(frames):
        result = tracker.track(colour, depth, k / 15.0)
        assert result.state is TrackingState.OK, result.reason
        error_m = np.linalg.norm(result.T_map_camera[:3, 3] - _relative(poses, k)[:3, 3])
        # The hashed block texture gives noisier corners than the simulator's (2 cm there).
        assert error_m < 0.03


def test_loop_closure_pulls_the_end_point_back(loop_frames):
    poses, frames = loop_frames
    end_errors = {}
    for closing in (False, True):
        tracker = OrbTracker(INTRINSICS, OrbTrackerConfig(loop_closure=closing))
        results = [tracker.track(c, d, k / 15.0) for k, (c, d) in enumerate(frames)]
        assert all(r.state is TrackingState.OK for r in results)
        end_errors[closing] = np.linalg.norm(results[-1].T_map_camera[:3, 3] - _relative(poses, -1)[:3, 3])
        assert any(r.loop_closed for r in results) == closing
    assert end_errors[True] < 0.5 * end_errors[False]


def test_black_image_and_empty_depth_report_lost_then_tracking_recovers(straight_frames):
    poses, frames = straight_frames
    tracker = OrbTracker(INTRINSICS)
    tracker.track(*frames[0], 0.0)
    black = tracker.track(np.zeros_like(frames[1][0]), frames[1][1], 0.1)
    assert black.state is TrackingState.LOST and "features" in black.reason
    no_depth = tracker.track(frames[2][0], np.zeros_like(frames[2][1]), 0.2)
    assert no_depth.state is TrackingState.LOST and "depth" in no_depth.reason
    back = tracker.track(*frames[3], 0.3)
    assert back.state is TrackingState.RELOCALISED
    assert np.linalg.norm(back.T_map_camera[:3, 3] - _relative(poses, 3)[:3, 3]) < 0.02


def test_bad_first_frames_keep_the_tracker_initialising(straight_frames):
    _, frames = straight_frames
    tracker = OrbTracker(INTRINSICS)
    result = tracker.track(np.zeros_like(frames[0][0]), frames[0][1], 0.0)
    assert result.state is TrackingState.INITIALISING
    assert tracker.track(*frames[0], 0.1).state is TrackingState.OK


def test_mismatched_or_wrong_type_frames_raise_a_clear_input_error(straight_frames):
    _, frames = straight_frames
    colour, depth = frames[0]
    tracker = OrbTracker(INTRINSICS)
    with pytest.raises(SlamInputError, match="differ in size"):
        tracker.track(colour, depth[:-10], 0.0)
    with pytest.raises(SlamInputError, match="uint8"):
        tracker.track(colour.astype(np.float32), depth, 0.0)
    with pytest.raises(SlamInputError, match="built for"):
        tracker.track(colour[:120, :160], depth[:120, :160], 0.0)


def test_reset_starts_a_new_map_at_the_next_frame(straight_frames):
    _, frames = straight_frames
    tracker = OrbTracker(INTRINSICS)
    for k in range(4):
        tracker.track(*frames[k], k / 15.0)
    tracker.reset()
    again = tracker.track(*frames[5], 1.0)
    assert again.state is TrackingState.OK
    np.testing.assert_allclose(again.T_map_camera, np.eye(4))


def _rgbd(colour: np.ndarray, depth_m: np.ndarray, k: int, intrinsics=INTRINSICS) -> RgbdFrame:
    depth_mm = np.clip(np.nan_to_num(depth_m) * 1000.0, 0, 65535).astype(np.uint16)
    return RgbdFrame(colour, depth_mm, intrinsics, stamp_ns=int(k * 1e9 / 15))


def test_slam_core_publishes_floor_aligned_pose_and_survives_bad_frames(straight_frames):
    poses, frames = straight_frames
    core = SlamCore("orb")
    outputs = [core.process(_rgbd(c, d, k)) for k, (c, d) in enumerate(frames[:4])]
    assert [o.state for o in outputs] == [TrackingState.OK] * 4
    assert outputs[0].state_changed and not outputs[1].state_changed
    x_m, y_m, yaw_rad = outputs[-1].pose2d
    assert x_m == pytest.approx(0.09, abs=0.01)  # driving forward is +x of the level map
    assert abs(y_m) < 0.01 and abs(yaw_rad) < 0.02
    bad = core.process(RgbdFrame(frames[4][0][:100], np.zeros((100, 320), np.uint16), INTRINSICS, 10))
    assert bad.state is TrackingState.LOST and "bad frame" in bad.reason and bad.state_changed
    assert bad.rates.yaw_rate_rps == 0.0


def test_slam_core_turns_backend_faults_into_lost(straight_frames, monkeypatch):
    _, frames = straight_frames
    core = SlamCore("orb")
    core.process(_rgbd(*frames[0], 0))

    def explode(*args, **kwargs):
        raise RuntimeError("solver blew up")

    monkeypatch.setattr(core.tracker, "track", explode)
    out = core.process(_rgbd(*frames[1], 1))
    assert out.state is TrackingState.LOST
    assert "solver blew up" in out.reason and core.errors == 1


def test_factory_names_the_backends_and_checks_settings():
    with pytest.raises(ValueError, match="unknown SLAM backend 'orbslam2'"):
        make_tracker("orbslam2", intrinsics=INTRINSICS)
    with pytest.raises(ValueError, match="min_inlier"):
        make_tracker("orb", {"min_inlier": 3}, intrinsics=INTRINSICS)
    assert isinstance(make_tracker("orb", {"orb": {"n_features": 500}}, intrinsics=INTRINSICS), OrbTracker)
    with pytest.raises(SlamBackendUnavailable, match="vocabulary"):
        make_tracker("orbslam3", {}, intrinsics=INTRINSICS)
