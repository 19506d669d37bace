"""The robot's own topology in simulation: every node its own process, real time, the real LCM link.

Each test launches the real processes (`sk8o router`, `sk8o record`, `sk8o node sim --motor-link lcm`,
`sk8o node bridge|arbiter|slam|perception|executive`) and reads the bridge's LCM output with an
independent LCM subscriber. A short mission: from the lab's start to a goal 2.7 m away, left of the island, at 320x240.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from bus_schemas.lcm_link import MOTION_REF_CHANNEL
from debug.rerun import format_report, rerun_recording
from executive.mission import load_mission
from executive.mission.worlds import mission_world
from robot.distributed import DistributedConfig, DistributedRun
from robot.topology import ROLES
from scenarios.execute import run_inputs
from scenarios.expand import expand
from scenarios.loader import load_scenario
from tests.conftest import REPO, python_env
from tests.robot.lcm_kit import LcmCollector, check_lcm_loopback, private_lcm_url

MISSION = REPO / "missions" / "reach_goal.yaml"
SHORT = ("goal.x=2.2", "goal.y=1.5")
STOP_WITHIN_S = 0.35  # SLAM killed -> zero references on the motor link


def _config(tmp_path, **kw) -> DistributedConfig:
    url = private_lcm_url()
    check_lcm_loopback(url)
    return DistributedConfig(mission=MISSION, record=tmp_path / "run.mcap", overrides=SHORT, width=320,
                             height=240, max_time_s=150.0, lcm_url=url, **kw)


def _moving(ref) -> bool:
    return ref.velocity_ref != 0.0 or ref.yaw_rate_ref != 0.0


def test_processes_started_in_reverse_order_run_the_mission_and_the_bridge_drives_over_lcm(tmp_path):
    cfg = _config(tmp_path, start_order=tuple(reversed(ROLES)))
    refs = LcmCollector(cfg.lcm_url, MOTION_REF_CHANNEL)
    try:
        summary = DistributedRun(cfg).run()
    finally:
        refs.close()
    assert summary.success, (summary.result, summary.reason, summary.logs)
    assert summary.contacts == 0 and not summary.safety_violations, summary.safety_violations[:3]
    assert summary.path_length_m > 2.0 and summary.distance_to_goal_m < 0.5
    # The independent subscriber heard the bridge drive the robot, in robot units, and stop it at the end.
    moving = [ref for _, ref in refs.items if _moving(ref)]
    assert len(moving) > 100
    assert max(ref.velocity_ref for ref in moving) > 4.0  # above 0.125 m/s: 8 robot units = 0.25 m/s
    assert not _moving(refs.items[-1][1])
    # The figures only this mode has were measured, not defaulted.
    assert summary.latency_samples > 100 and 0.0 < summary.latency_ms["p50"] < 1000.0
    assert summary.frames_published >= summary.latency_samples
    assert {p.role for p in summary.processes} == set(ROLES) and all(p.cpu_s > 0 for p in summary.processes)
    assert 0.0 < summary.first_command_s <= summary.startup_s
    # The recorder process names the executive's mission and --set values: the rerun needs neither
    # retyped, and without the --set values it would report a divergence that never happened.
    report = rerun_recording(cfg.record)
    assert (report.mission_file, report.overrides) == (str(MISSION.resolve()), list(SHORT))
    assert report.identical, format_report(report)


def test_slam_killed_mid_drive_stops_the_robot_at_once_and_the_mission_ends_cleanly(tmp_path):
    cfg = _config(tmp_path)
    refs = LcmCollector(cfg.lcm_url, MOTION_REF_CHANNEL)
    run = DistributedRun(cfg)
    try:
        run.start()
        refs.wait_for(lambda ref: _moving(ref) and ref.mode == 1, timeout_s=90.0)  # AUTO, driving
        killed = time.monotonic()
        run.launcher.procs["slam"].kill()
        stopped_at, _ = refs.wait_for(lambda ref: not _moving(ref), timeout_s=5.0, after=killed)
        # While SLAM is gone nothing moves the robot.
        restarted = time.monotonic()
        run.launcher.start("slam", wait=True)
        assert not any(_moving(ref) for t, ref in refs.items if stopped_at <= t < restarted)
        run.wait()
        summary = run.finish()
    finally:
        run.close()
        refs.close()
    assert stopped_at - killed <= STOP_WITHIN_S, f"zero references {stopped_at - killed:.3f} s after the kill"
    # The restarted SLAM has a new map frame: the mission goes on or fails saying why, never on stale data.
    assert summary.success or "map frame" in summary.reason, (summary.result, summary.reason)
    assert summary.contacts == 0 and not summary.safety_violations, summary.safety_violations[:3]
    assert [p.restarts for p in summary.processes if p.role == "slam"] == [1]


@pytest.mark.parametrize("argv, says", [
    (["sim", str(MISSION), "--processes", "--cover-camera", "1:1"], "--processes does not support --cover-camera"),
    (["sim", str(MISSION), "--processes", "--set", "goal.x=nope"], "goal.x"),
    (["node", "sim", "--motor-link", "lcm", "--lockstep"], "--motor-link lcm needs real time"),
])
def test_misuse_of_the_process_topology_is_one_line_and_exit_2(argv, says, tmp_path):
    out = subprocess.run([sys.executable, "-m", "sk8o.cli", *argv], capture_output=True, text=True, cwd=tmp_path,
                         env=python_env(), timeout=60)
    assert out.returncode == 2, out.stderr
    assert says in out.stderr and "Traceback" not in out.stderr
    assert not list(tmp_path.rglob("*.mcap"))  # nothing started, nothing left behind


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["corridor_door", "thesis_lab"])
def test_a_scenario_run_as_processes_has_the_lockstep_outcome(tmp_path, scenario):
    """The lockstep suite's expectations (tests/scenarios), on the process topology (about 1.5 min each)."""
    url = private_lcm_url()
    check_lcm_loopback(url)
    (spec,) = expand(load_scenario(REPO / "missions" / "scenarios" / f"{scenario}.yaml"))
    inputs = run_inputs(spec, tmp_path)
    mission = Path(inputs.mission)
    cfg = DistributedConfig(mission=mission, record=tmp_path / "run.mcap", width=320, height=240, max_time_s=240.0,
                            lcm_url=url, overrides=inputs.overrides,
                            world=inputs.world or mission_world(load_mission(mission)) or "lab")
    summary = DistributedRun(cfg).run()
    assert summary.success, (summary.result, summary.reason, summary.logs)
    assert summary.contacts == 0 and not summary.safety_violations, summary.safety_violations[:3]
    assert summary.distance_to_goal_m <= 0.2
