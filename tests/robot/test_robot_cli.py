"""The robot's commands answer clearly without hardware and refuse bad settings before touching the link."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sk8o.cli import build_parser, main
from tests.conftest import python_env


def test_robot_commands_are_registered():
    choices = build_parser()._subparsers._group_actions[0].choices
    assert {"router", "bridge", "realsense"} <= set(choices)


def test_bridge_refuses_a_config_with_an_out_of_range_scale(tmp_path, capsys):
    cfg = tmp_path / "robot.yaml"
    cfg.write_text("scale:\n  velocity_mps: 25\n")  # cm/s written as m/s
    assert main(["bridge", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}:2:3: scale.velocity_mps: expected a number in [0.001, 3]" in err


def test_realsense_without_a_camera_exits_2_with_the_reason(capsys):
    from robot.rs_import import import_pyrealsense2

    rs = import_pyrealsense2()

    if len(rs.context().query_devices()) > 0:
        pytest.skip("a RealSense is connected to this machine")
    assert main(["realsense", "--no-scouting", "--listen", "tcp/127.0.0.1:0"]) == 2
    assert "no RealSense camera is connected" in capsys.readouterr().err


def test_realsense_write_sim_makes_a_recording_the_source_plays(tmp_path):
    out = tmp_path / "lab.db3"
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "realsense", "--write-sim", str(out), "--width", "96",
                           "--height", "72", "--frames", "6"], env=python_env(), capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    from robot.realsense import RealSenseSettings, RealSenseSource

    with RealSenseSource(RealSenseSettings(recording=out, timeout_s=0.3)) as source:
        frame = next(source.frames())
    assert frame.depth_mm.shape == (72, 96)
