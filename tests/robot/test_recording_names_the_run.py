"""A recording of a mission names what `sk8o rerun` needs, whichever process writes it.

The process topologies record in a process of their own (`sk8o record`), which knows nothing of the
executive's mission; before, their recordings named no mission at all and the rerun refused them, and
`sk8o run --record` named the mission but not its --set values, so a rerun without them diverged.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from common.run_metadata import DEFAULT_TICK_RATE_HZ
from debug.rerun import _mission_source
from debug.scan import scan
from robot.topology import RobotProcesses, SimulatedRobot
from skills.planning.kernels import implementation, implementation_of_a_new_process
from tests.conftest import REPO, python_env

MISSION = REPO / "missions" / "reach_goal.yaml"
SETS = ("goal.x=2.2", "goal={x: 1.0, y: 5.5}")


def _metadata_of(argv: tuple[str, ...]) -> dict[str, str]:
    pairs = [argv[i + 1] for i, a in enumerate(argv) if a == "--metadata"]
    return dict(pair.split("=", 1) for pair in pairs)


def test_both_topologies_tell_their_recorder_the_mission_the_sets_and_the_rate(tmp_path):
    robot = RobotProcesses(mission=MISSION, config=REPO / "deploy" / "robot.yaml", overrides=SETS,
                           record=tmp_path / "run.mcap")
    sim = SimulatedRobot(mission=MISSION, overrides=SETS, record=tmp_path / "sim.mcap")
    for topology in (robot, sim):
        meta = _metadata_of(topology.role("recorder").argv)
        assert _mission_source(meta, None, ()) == (str(MISSION.resolve()), list(SETS))
        assert float(meta["control_period_s"]) == 1.0 / DEFAULT_TICK_RATE_HZ
        assert meta["planner_searches"] == implementation_of_a_new_process()


def test_a_new_process_would_plan_with_the_searches_predicted_for_it(monkeypatch):
    assert implementation_of_a_new_process() == implementation()
    monkeypatch.setenv("SK8O_PLANNING_KERNELS", "0")
    assert implementation_of_a_new_process() == "scipy"


def test_sk8o_record_stores_its_metadata_entries_in_the_file(tmp_path, endpoint):
    out = tmp_path / "rec.mcap"
    overrides = json.dumps(list(SETS))
    done = subprocess.run([sys.executable, "-m", "sk8o.cli", "record", "-o", str(out), "--duration", "0.3",
                           "--metadata", f"mission={MISSION}", "--metadata", f"overrides={overrides}",
                           "--no-scouting", "--listen", endpoint], env=python_env(), capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    meta = scan(Path(out), ()).sk8o_metadata
    assert meta["mission"] == str(MISSION) and json.loads(meta["overrides"]) == list(SETS)
