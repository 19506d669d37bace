"""`sk8o run` on a machine without the robot's hardware fails clearly and never simulates."""

from __future__ import annotations

import subprocess
import sys

from tests.conftest import REPO, python_env


def _run(tmp_path, config_text: str):
    cfg = tmp_path / "robot.yaml"
    cfg.write_text(config_text)
    return subprocess.run([sys.executable, "-m", "sk8o.cli", "run", str(REPO / "missions" / "reach_goal.yaml"),
                           "--config", str(cfg)], env=python_env(), capture_output=True, text=True, timeout=120)


def test_run_without_a_camera_names_the_missing_camera_and_does_not_simulate(tmp_path, endpoint):
    r = _run(tmp_path, f"bus: {{mode: peer, listen: [{endpoint}], multicast_scouting: false, "
                       f"gossip_scouting: false}}\n")
    assert r.returncode == 2
    assert "RealSense" in r.stderr and "D455" in r.stderr
    assert "sim" not in r.stdout.lower()


def test_run_with_no_router_says_so(tmp_path, endpoint):
    r = _run(tmp_path, f"bus: {{mode: client, connect: [{endpoint}], multicast_scouting: false, "
                       f"gossip_scouting: false}}\n")
    assert r.returncode == 2
    assert "router" in r.stderr


def test_run_with_a_broken_config_names_file_and_line(tmp_path):
    r = _run(tmp_path, "bus:\n  mode: clinet\n")
    assert r.returncode == 2
    assert "robot.yaml:2" in r.stderr
