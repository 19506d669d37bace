import argparse

import cv2
import pytest

from sk8o.commands import sim_render


def run_cli(argv):
    parser = argparse.ArgumentParser()
    sim_render.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_sim_render_writes_colour_and_depth_side_by_side(tmp_path, capsys):
    out = tmp_path / "view.png"
    assert run_cli(["sim-render", "lab", "--pose", "1,3,0", "-o", str(out),
                    "--width", "160", "--height", "120"]) == 0
    image = cv2.imread(str(out))
    assert image is not None
    assert image.shape[1] > 2 * 160, "colour, depth and a scale bar"
    assert image.shape[0] >= 120
    assert str(out) in capsys.readouterr().out


def test_sim_render_reports_a_bad_pose_and_world(tmp_path, capsys):
    assert run_cli(["sim-render", "lab", "--pose", "1,3", "-o", str(tmp_path / "v.png")]) == 2
    assert "x,y,yaw" in capsys.readouterr().err
    assert run_cli(["sim-render", "lab_x", "-o", str(tmp_path / "v.png")]) == 2
    assert "did you mean 'lab'" in capsys.readouterr().err


def test_parse_pose_reads_yaw_in_degrees():
    x, y, yaw = sim_render.parse_pose("1.5,-2,90")
    assert (x, y) == (1.5, -2.0) and yaw == pytest.approx(1.5707963)


def test_sk8o_cli_offers_sim_render(tmp_path):
    from sk8o.cli import main

    out = tmp_path / "corridor.png"
    assert main(["sim-render", "corridor", "-o", str(out), "--width", "80", "--height", "60"]) == 0
    assert cv2.imread(str(out)) is not None
