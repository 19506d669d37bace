"""`sk8o slam-eval`: wrong inputs are one-line errors (status 2); --json is the text's figures, stdout only."""

from __future__ import annotations

import json
import math

import pytest

from common.camera import D455_640x480
from sk8o.cli import main

SMALL = ["--width", "160", "--frames", "8"]


def _slam_eval(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(["slam-eval", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _write_drive(path, *, truth_after_frames: bool = False, camera: bool = True) -> None:
    """A short recorded drive: camera/rgbd and sim/truth (the truth can start after every frame)."""
    from bus_schemas import sk8o_msgs_pb2 as m
    from common.camera import frame_to_msg
    from common.geometry import fill_transform
    from common.recording import McapRecordingWriter
    from sim.profiles import generate_sequence
    from sim.world import load_world
    from sk8o.commands.slam_eval import start_pose

    drive = list(generate_sequence(load_world("lab"), "straight_5m", D455_640x480.scaled(160, 120), max_frames=4,
                                   start_pose=start_pose("lab", "straight_5m")))
    last_ns = drive[-1][0].stamp_ns
    writer = McapRecordingWriter(path)
    for k, (frame, T_truth) in enumerate(drive):
        truth = m.SimTruth()
        fill_transform(truth.t_map_camera, T_truth)
        truth_ns = last_ns + 1000 + k if truth_after_frames else frame.stamp_ns
        writer.write("sim/truth", truth.SerializeToString(), truth_ns, truth_ns, k)
        if camera:
            writer.write("camera/rgbd", frame_to_msg(frame).SerializeToString(), frame.stamp_ns + 1,
                         frame.stamp_ns, k)
    writer.finish()


def test_a_missing_recording_is_one_line_and_status_2(tmp_path, capsys):
    code, out, err = _slam_eval([str(tmp_path / "drive.mcap"), "-o", str(tmp_path)], capsys)
    assert code == 2 and out == ""
    assert _one_line(err) == f"sk8o slam-eval: {tmp_path / 'drive.mcap'}: no such recording"


@pytest.mark.parametrize("name", ["notes.txt", "drive.mcap"])
def test_a_text_file_is_not_an_mcap_recording_whatever_its_name(name, tmp_path, capsys):
    text = tmp_path / name
    text.write_text("frame 1: 3.2 cm\n")
    code, out, err = _slam_eval([str(text), "-o", str(tmp_path)], capsys)
    assert code == 2 and out == ""
    assert "not an MCAP recording" in _one_line(err)
    assert "0 frames" not in err


def test_a_recording_whose_frames_all_come_before_the_truth_has_no_usable_frames(tmp_path, capsys):
    path = tmp_path / "drive.mcap"
    _write_drive(path, truth_after_frames=True)
    code, out, err = _slam_eval([str(path), "-o", str(tmp_path)], capsys)
    assert code == 2 and out == ""
    line = _one_line(err)
    assert "no usable frames" in line and "4 come before the first sim/truth pose" in line


def test_a_recording_without_camera_frames_says_what_it_needs(tmp_path, capsys):
    path = tmp_path / "truth_only.mcap"
    _write_drive(path, camera=False)
    code, out, err = _slam_eval([str(path), "-o", str(tmp_path)], capsys)
    assert code == 2 and out == ""
    assert "needs camera/rgbd frames and sim/truth poses, the recording has 0 and 4" in _one_line(err)


def test_json_is_one_object_on_stdout_with_finite_figures_in_metres(tmp_path, capsys):
    code, out, err = _slam_eval(["lab:straight_5m", *SMALL, "--json", "-o", str(tmp_path)], capsys)
    assert code == 0, err
    assert len(out.splitlines()) == 1
    report = json.loads(out)
    assert report["sequence"] == "lab:straight_5m" and report["backend"] == "orb"
    assert report["frames"] == 8 and report["frames_tracked"] + report["frames_lost"] <= 8
    for key in ("ate_rmse_m", "rpe_trans_m", "rpe_rot_deg", "ms_per_frame_p50", "ms_per_frame_p95"):
        assert isinstance(report[key], float) and math.isfinite(report[key]), key
    assert 0 < report["ate_rmse_m"] < 0.05  # metres: a few mm here, never centimetres read as metres
    assert (tmp_path / "lab_straight_5m_orb_estimate.tum").is_file()
    assert report["estimate_tum"] == str(tmp_path / "lab_straight_5m_orb_estimate.tum")
    # The progress went to stderr (a plain line when stderr is not a terminal), never to stdout.
    assert "lab:straight_5m: rendering frame 1/8" in err


def test_quiet_shows_no_progress(tmp_path, capsys):
    code, out, err = _slam_eval(["lab:straight_5m", "--width", "160", "--frames", "3", "--quiet", "--json",
                                 "-o", str(tmp_path)], capsys)
    assert code == 0 and err == ""
    assert json.loads(out)["frames"] == 3


def test_the_text_report_shows_the_json_figures_at_a_readable_precision(tmp_path):
    from sk8o.commands.slam_eval import evaluate, format_report, load_sequence, report_dict

    frames, intrinsics, _ = load_sequence("lab:straight_5m", width=160, max_frames=8)
    report = evaluate(frames, intrinsics)
    figures = report_dict(report, "lab:straight_5m", tmp_path / "e.tum", tmp_path / "t.tum")
    text = format_report(report, "lab:straight_5m", tmp_path / "e.tum", tmp_path / "t.tum")
    ate_row = next(line for line in text.splitlines() if "ATE RMSE" in line)
    assert ate_row.split()[-2:] == [f"{figures['ate_rmse_m'] * 100:.3f}", "cm"]
    assert float(ate_row.split()[-2]) > 0  # a few mm is not "0.00 cm"
    assert f"{figures['rpe_trans_m'] * 1000:.1f} mm" in text


def test_too_few_tracked_poses_read_as_not_available_and_json_null(tmp_path):
    from perception.slam.evaluate import SequenceReport
    from sk8o.commands.slam_eval import format_report, report_dict

    nan = float("nan")
    report = SequenceReport(backend="orb", frames=1, frames_tracked=1, frames_lost=0, relocalisations=0,
                            loop_closures=0, ate_rmse_m=nan, rpe_trans_m=nan, rpe_rot_deg=nan, ms_p50=4.0, ms_p95=4.0)
    text = format_report(report, "x", tmp_path / "e.tum", tmp_path / "t.tum")
    assert "nan" not in text and text.count("n/a (too few tracked poses)") == 2
    figures = json.loads(json.dumps(report_dict(report, "x", tmp_path / "e.tum", tmp_path / "t.tum")))
    assert figures["ate_rmse_m"] is None and figures["rpe_trans_m"] is None


def test_the_stress_spin_is_a_sequence_too_and_an_unknown_drive_lists_it(tmp_path, capsys):
    """The 45 deg/s spin (beyond the thesis' turn rate) renders where spin_30dps does."""
    code, out, err = _slam_eval(["lab:spin_45dps", *SMALL, "--json", "-o", str(tmp_path)], capsys)
    assert code == 0, err
    report = json.loads(out)
    assert report["frames"] == 8 and math.isfinite(report["ate_rmse_m"])
    code, _, err = _slam_eval(["lab:spin_60dps", *SMALL], capsys)
    assert code == 2 and "spin_45dps" in _one_line(err)
