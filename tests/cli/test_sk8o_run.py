"""`sk8o run` on a machine without the robot's hardware fails clearly and never simulates."""

from __future__ import annotations

import os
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


def test_run_as_processes_without_a_camera_names_it_and_leaves_no_process_behind(tmp_path, endpoint):
    router = subprocess.Popen([sys.executable, "-m", "sk8o.cli", "router", "--listen", endpoint], env=python_env(),
                              stdout=subprocess.PIPE, text=True)
    try:
        assert "listening" in router.stdout.readline()
        cfg = tmp_path / "robot.yaml"
        cfg.write_text(f"bus: {{mode: client, connect: [{endpoint}], multicast_scouting: false, "
                       f"gossip_scouting: false}}\n")
        r = subprocess.run([sys.executable, "-m", "sk8o.cli", "run", str(REPO / "missions" / "reach_goal.yaml"),
                            "--config", str(cfg), "--processes", "--record", str(tmp_path / "run.mcap")],
                           env=python_env(), capture_output=True, text=True, timeout=180)
    finally:
        router.terminate()
        router.wait(timeout=10)
    assert r.returncode == 2, r.stderr
    assert "camera" in r.stderr and "RealSense" in r.stderr and "D455" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and "sim" not in r.stdout.lower()
    assert (tmp_path / "run.logs" / "camera.stderr").exists()  # the camera process really ran and said why
    # Every process it started has exited (stopped in order, the rest killed).
    alive = [pid for pid in os.listdir("/proc") if pid.isdigit() and str(cfg) in _cmdline(pid)]
    assert not alive, alive


def test_run_as_processes_refuses_a_fixed_listen_endpoint_only_one_process_could_open(tmp_path, endpoint):
    r = _run_args(tmp_path, f"bus: {{mode: peer, listen: [{endpoint}], multicast_scouting: false, "
                            f"gossip_scouting: false}}\n", "--processes")
    assert r.returncode == 2
    assert "fixed endpoint" in r.stderr and "Traceback" not in r.stderr


def _run_args(tmp_path, config_text: str, *extra: str):
    cfg = tmp_path / "robot.yaml"
    cfg.write_text(config_text)
    return subprocess.run([sys.executable, "-m", "sk8o.cli", "run", str(REPO / "missions" / "reach_goal.yaml"),
                           "--config", str(cfg), *extra], env=python_env(), capture_output=True, text=True, timeout=120)


def _cmdline(pid: str) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""
