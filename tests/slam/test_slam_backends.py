"""The ORB vocabulary builder, the optional ORB-SLAM3 adapter and the slam-eval command."""

from __future__ import annotations

import numpy as np
import pytest

from common.camera import D455_640x480
from perception.slam.types import SlamBackendUnavailable, TrackingState
from perception.slam.vocabulary import (
    VocabularyError,
    build_vocabulary,
    collect_descriptors,
    read_dbow2_header,
    write_dbow2_text,
)
from sk8o.commands.slam_eval import evaluate, sim_frames

SMALL = D455_640x480.scaled(320, 240)


@pytest.fixture(scope="module")
def lab_frames():
    return sim_frames("lab", "spin_30dps", width=320, max_frames=20)


@pytest.fixture(scope="module")
def vocabulary_file(tmp_path_factory, lab_frames):
    descriptors, owners = collect_descriptors(f[0] for f in lab_frames[::4])
    vocabulary = build_vocabulary(descriptors, owners, k=6, levels=3)
    return write_dbow2_text(vocabulary, tmp_path_factory.mktemp("vocab") / "orbvoc.txt"), vocabulary


def test_vocabulary_file_has_dbow2_header_and_one_line_per_node(vocabulary_file):
    path, vocabulary = vocabulary_file
    k, levels, n_nodes = read_dbow2_header(path)
    assert (k, levels) == (6, 3)
    assert n_nodes == len(vocabulary.parent)
    first_node = path.read_text().splitlines()[1].split()
    assert len(first_node) == 2 + 32 + 1  # parent, is_leaf, 32 descriptor bytes, weight
    assert not path.read_text().endswith("\n")
    # Parents come before children and leaf weights are IDF values (never negative).
    assert np.all(vocabulary.parent < np.arange(1, len(vocabulary.parent) + 1))
    assert np.all(vocabulary.weights[vocabulary.is_leaf] >= 0.0)
    assert 0 < vocabulary.n_words <= 6 ** 3


def test_vocabulary_refuses_black_frames_and_bad_shapes():
    with pytest.raises(VocabularyError, match="black"):
        collect_descriptors([np.zeros((120, 160, 3), np.uint8)])
    with pytest.raises(VocabularyError, match="k <= 20"):
        build_vocabulary(np.zeros((100, 32), np.uint8), np.zeros(100, np.int64), k=40)


def test_orbslam3_backend_without_a_vocabulary_file_says_how_to_build_one(tmp_path):
    from perception.slam.factory import make_tracker

    with pytest.raises(SlamBackendUnavailable, match="slam-vocab"):
        make_tracker("orbslam3", {"vocabulary": str(tmp_path / "missing.txt")}, intrinsics=SMALL)


def test_orbslam3_backend_tracks_the_lab_with_a_built_vocabulary(vocabulary_file, lab_frames):
    pytest.importorskip("pyorbslam3")
    path, _ = vocabulary_file
    report = evaluate(lab_frames, SMALL, "orbslam3", {"vocabulary": str(path)})
    assert report.results[0].state in (TrackingState.OK, TrackingState.INITIALISING)
    assert report.frames_tracked >= report.frames - 2
    assert report.ate_rmse_m < 0.02


def test_slam_eval_command_prints_the_scores_and_writes_tum_files(tmp_path, capsys):
    from sk8o.cli import main

    code = main(["slam-eval", "lab:straight_5m", "--width", "320", "--frames", "12", "-o", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "ATE RMSE" in out and "tracked          12" in out
    estimate = (tmp_path / "lab_straight_5m_orb_estimate.tum").read_text().splitlines()
    truth = (tmp_path / "lab_straight_5m_truth.tum").read_text().splitlines()
    assert len(estimate) == len(truth) == 12


def test_slam_eval_command_rejects_a_malformed_sequence(capsys):
    from sk8o.cli import main

    assert main(["slam-eval", "lab-circle"]) == 2
    assert "WORLD:PROFILE" in capsys.readouterr().err
    assert main(["slam-eval", "lab:figure_8"]) == 2
    assert "unknown drive profile" in capsys.readouterr().err


def test_slam_eval_scores_a_recording_with_camera_frames_and_truth(tmp_path, capsys):
    from bus_schemas import sk8o_msgs_pb2 as m
    from common.camera import frame_to_msg
    from common.geometry import fill_transform
    from common.recording import McapRecordingWriter
    from sim.profiles import generate_sequence
    from sim.world import load_world
    from sk8o.cli import main
    from sk8o.commands.slam_eval import start_pose

    path = tmp_path / "drive.mcap"
    writer = McapRecordingWriter(path)
    world = load_world("lab")
    for k, (frame, T_truth) in enumerate(generate_sequence(world, "straight_5m", SMALL, max_frames=10,
                                                           start_pose=start_pose("lab", "straight_5m"))):
        truth = m.SimTruth()
        fill_transform(truth.t_map_camera, T_truth)
        writer.write("sim/truth", truth.SerializeToString(), frame.stamp_ns, frame.stamp_ns, k)
        writer.write("camera/rgbd", frame_to_msg(frame).SerializeToString(), frame.stamp_ns + 1,
                     frame.stamp_ns, k)
    writer.finish()

    assert main(["slam-eval", str(path), "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "tracked          10" in out
    ate_cm = float(out.split("ATE RMSE")[1].split("cm")[0])
    assert ate_cm < 2.0
