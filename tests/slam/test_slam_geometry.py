"""Pure parts of SLAM: pose graph, alignment and error metrics, TUM files, matching helpers, rates."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from common.geometry import R_BODY_OPTICAL, invert_transform, make_transform, rot_x, rot_y, rot_z
from perception.slam.evaluate import TrajectoryError, ate_rmse_m, read_tum, rpe, umeyama_alignment, write_tum
from perception.slam.features import hamming, sample_depth_m
from perception.slam.posegraph import Edge, PoseGraphError, optimise_pose_graph
from perception.slam.rates import RateEstimator


def _square_loop(n_side: int = 5, step_m: float = 0.5) -> list[np.ndarray]:
    """Poses driving a square and turning left at each corner, ending back at the start."""
    poses = []
    T = np.eye(4)
    for _ in range(4):
        for _ in range(n_side):
            poses.append(T.copy())
            T = T @ make_transform(np.eye(3), (step_m, 0.0, 0.0))
        T = T @ make_transform(rot_z(math.pi / 2), (0.0, 0.0, 0.0))
    return poses


def test_pose_graph_loop_edge_pulls_drifted_chain_back_to_truth():
    truth = _square_loop()
    rng = np.random.default_rng(3)
    # Odometry with a small yaw bias per step: the chain drifts away from the square.
    drift = make_transform(rot_z(math.radians(1.5)), (0.0, 0.01, 0.0))
    odometry = [invert_transform(a) @ b @ drift for a, b in zip(truth[:-1], truth[1:], strict=True)]
    chained = [truth[0]]
    for step in odometry:
        chained.append(chained[-1] @ step)
    edges = [Edge(i, i + 1, odometry[i]) for i in range(len(odometry))]
    loop_measured = invert_transform(truth[0]) @ truth[-1] @ make_transform(rot_x(1e-3), rng.normal(0, 1e-3, 3))
    edges.append(Edge(0, len(truth) - 1, loop_measured))

    corrected = optimise_pose_graph(chained, edges)

    end_before = np.linalg.norm(chained[-1][:3, 3] - truth[-1][:3, 3])
    end_after = np.linalg.norm(corrected[-1][:3, 3] - truth[-1][:3, 3])
    assert end_before > 0.2
    assert end_after < 0.1 * end_before
    np.testing.assert_allclose(corrected[0], chained[0])


def test_pose_graph_without_loop_keeps_the_odometry_chain():
    truth = _square_loop(3)
    edges = [Edge(i, i + 1, invert_transform(a) @ b)
             for i, (a, b) in enumerate(zip(truth[:-1], truth[1:], strict=True))]
    corrected = optimise_pose_graph(truth, edges)
    for a, b in zip(corrected, truth, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-6)


def test_pose_graph_rejects_edges_to_missing_nodes():
    with pytest.raises(PoseGraphError, match="does not join"):
        optimise_pose_graph([np.eye(4), np.eye(4)], [Edge(0, 5, np.eye(4))])


def test_umeyama_recovers_a_rigid_motion():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(50, 3))
    R = rot_z(0.7) @ rot_y(-0.3) @ rot_x(0.2)
    t = np.array([1.0, -2.0, 0.5])
    R_est, t_est, scale = umeyama_alignment(points, points @ R.T + t)
    np.testing.assert_allclose(R_est, R, atol=1e-9)
    np.testing.assert_allclose(t_est, t, atol=1e-9)
    assert scale == 1.0


def test_ate_ignores_the_frame_and_measures_noise():
    rng = np.random.default_rng(1)
    truth = np.stack([make_transform(rot_z(0.05 * k), (0.1 * k, 0.02 * k * k, 0.0)) for k in range(40)])
    moved = np.stack([make_transform(rot_z(1.0), (3.0, -1.0, 0.2)) @ T for T in truth])
    assert ate_rmse_m(moved, truth) < 1e-9
    noisy = moved.copy()
    noisy[:, :3, 3] += rng.normal(0.0, 0.01, (40, 3))
    assert 0.005 < ate_rmse_m(noisy, truth) < 0.02


def test_ate_needs_three_poses():
    with pytest.raises(TrajectoryError, match="at least 3"):
        ate_rmse_m(np.stack([np.eye(4)] * 2), np.stack([np.eye(4)] * 2))


def test_rpe_sees_a_per_step_error():
    truth = np.stack([make_transform(np.eye(3), (0.1 * k, 0.0, 0.0)) for k in range(10)])
    estimate = np.stack([make_transform(np.eye(3), (0.11 * k, 0.0, 0.0)) for k in range(10)])
    trans, rot = rpe(estimate, truth)
    assert trans == pytest.approx(0.01, abs=1e-9)
    assert rot == pytest.approx(0.0, abs=1e-6)


def test_tum_file_round_trip(tmp_path):
    poses = [make_transform(rot_z(0.3 * k) @ rot_x(0.1), (k, -k, 0.5)) for k in range(5)]
    stamps = [0.5 * k for k in range(5)]
    path = tmp_path / "traj.tum"
    write_tum(path, stamps, poses)
    first = path.read_text().splitlines()[1].split()
    assert len(first) == 8
    read_stamps, read_poses = read_tum(path)
    np.testing.assert_allclose(read_stamps, stamps)
    np.testing.assert_allclose(read_poses, np.stack(poses), atol=1e-5)


def test_tum_reader_names_the_bad_line(tmp_path):
    path = tmp_path / "bad.tum"
    path.write_text("# comment\n0 1 2 3 0 0 0 1\n1 2 3\n")
    with pytest.raises(TrajectoryError, match="bad.tum:3"):
        read_tum(path)


def test_hamming_matches_opencv_norm():
    rng = np.random.default_rng(2)
    a = rng.integers(0, 256, (20, 32), dtype=np.uint8)
    b = rng.integers(0, 256, (20, 32), dtype=np.uint8)
    expected = [cv2.norm(x, y, cv2.NORM_HAMMING) for x, y in zip(a, b, strict=True)]
    np.testing.assert_array_equal(hamming(a, b), expected)


def test_depth_sampling_is_exact_on_a_plane_and_refuses_edges():
    # A floor-like plane: inverse depth linear in the row.
    rows = np.arange(60, dtype=np.float64)[:, None]
    depth = np.repeat(1.0 / (0.1 + 0.01 * rows), 80, axis=1).astype(np.float32)
    z = sample_depth_m(depth, np.array([[10.0, 20.5], [40.25, 33.75]]))
    np.testing.assert_allclose(z, [1.0 / (0.1 + 0.01 * 20.5), 1.0 / (0.1 + 0.01 * 33.75)], rtol=1e-5)
    depth[:, 41:] = 5.0
    assert np.isnan(sample_depth_m(depth, np.array([[40.5, 10.0]])))[0]


def test_rate_estimator_reports_the_spin_rate_and_restarts_after_reset():
    rates = RateEstimator()
    yaw_rate = math.radians(30.0)
    outputs = [rates.update(k / 15.0, make_transform(rot_z(yaw_rate * k / 15.0) @ R_BODY_OPTICAL, (0, 0, 0)))
               for k in range(5)]
    assert outputs[0].yaw_rate_rps == 0.0
    for out in outputs[1:]:
        assert out.yaw_rate_rps == pytest.approx(yaw_rate, rel=1e-6)
        assert abs(out.pitch_rate_rps) < 1e-9 and abs(out.roll_rate_rps) < 1e-9
    rates.reset()
    assert rates.update(1.0, np.eye(4)).yaw_rate_rps == 0.0


def test_rate_estimator_sees_pitch_as_the_robot_leans():
    rates = RateEstimator()
    pitch_rate = math.radians(20.0)
    for k in range(3):
        out = rates.update(k * 0.1, make_transform(rot_y(pitch_rate * k * 0.1) @ R_BODY_OPTICAL, (0, 0, 0)))
    assert out.pitch_rate_rps == pytest.approx(pitch_rate, rel=1e-6)
    assert abs(out.yaw_rate_rps) < 1e-9
