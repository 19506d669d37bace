"""sk8o plot: the PNG shows the grid, trajectories, the goal and the incident markers."""

from __future__ import annotations

import cv2
import numpy as np

from debug.plot import GOAL_BGR, LOST_BGR, OCCUPIED_BGR, PAUSE_BGR, PLOT_TOPICS, SLAM_BGR, TRUTH_BGR, render_run
from debug.scan import scan
from sk8o.cli import main as sk8o


def count_colour(img: np.ndarray, bgr) -> int:
    return int(np.count_nonzero(np.all(img == np.array(bgr, dtype=np.uint8), axis=-1)))


def test_plot_draws_trajectories_goal_and_one_marker_per_incident(mission_recording):
    img, summary = render_run(scan(mission_recording, PLOT_TOPICS))
    assert summary.rate_pauses == 1 and summary.tracking_losses == 1
    assert summary.slam_poses > 0 and summary.truth_poses > summary.slam_poses  # no pose while covered
    for colour in (SLAM_BGR, TRUTH_BGR, GOAL_BGR, PAUSE_BGR, LOST_BGR, OCCUPIED_BGR):
        assert count_colour(img, colour) > 20, colour


def test_plot_cli_writes_a_readable_png(mission_recording, tmp_path, capsys):
    out = tmp_path / "run.png"
    assert sk8o(["plot", str(mission_recording), "-o", str(out)]) == 0
    img = cv2.imread(str(out))
    assert img is not None and img.shape[0] > 300 and img.shape[1] > 300
    assert "1 rate pauses, 1 tracking losses" in capsys.readouterr().out


def test_plot_video_shows_the_run_growing_over_time(mission_recording, tmp_path, capsys):
    out = tmp_path / "run.mp4"
    assert sk8o(["plot", str(mission_recording), "-o", str(tmp_path / "run.png"), "--video", str(out),
                 "--video-speed", "30"]) == 0
    video = cv2.VideoCapture(str(out))
    frames = []
    while True:
        ok, frame = video.read()
        if not ok:
            break
        frames.append(frame)
    assert len(frames) >= 10 and f"{len(frames)} frames" in capsys.readouterr().out
    # The trajectory is drawn as it was driven: more of it at the end than at the start.
    first, last = (int(np.count_nonzero(np.abs(f.astype(int) - np.array(SLAM_BGR)).sum(axis=2) < 60))
                   for f in (frames[0], frames[-1]))
    assert last > first + 100


def test_costmap_picture_shows_the_layers_the_path_and_the_free_distance(mission_recording, tmp_path, capsys):
    from debug.costmap_picture import COLOURS, FREE_RUN_BGR, PATH_BGR, ROBOT_BGR

    out = tmp_path / "nav.png"
    assert sk8o(["plot", str(mission_recording), "--costmap-at", "6.0", "-o", str(out)]) == 0
    assert "free ahead" in capsys.readouterr().out
    img = cv2.imread(str(out))
    for colour in (COLOURS["seen free"], COLOURS["occupied"], COLOURS["inflation (centre may not enter)"],
                   PATH_BGR, FREE_RUN_BGR, ROBOT_BGR):
        assert count_colour(img, colour) > 20, colour


def test_costmap_picture_before_any_grid_is_a_clear_error(mission_recording, tmp_path, capsys):
    assert sk8o(["plot", str(mission_recording), "--costmap-at", "0.0", "-o", str(tmp_path / "x.png")]) == 2
    assert "no grid and pose at or before t = 0.0 s" in capsys.readouterr().err


def test_costmap_picture_after_the_recording_ends_is_a_clear_error(mission_recording, tmp_path, capsys):
    assert sk8o(["plot", str(mission_recording), "--costmap-at", "9999", "-o", str(tmp_path / "x.png")]) == 2
    assert "the recording ends at t = " in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()
