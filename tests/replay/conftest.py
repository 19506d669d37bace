"""Recorded missions for the replay and decision-debugging tests.

Until `sk8o sim` records whole missions, the recordings come from the executive driven on scripted
inputs (debug.synthetic), written in the order a live run writes them.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MISSION = REPO / "missions" / "reach_goal.yaml"
# Explicit values, so the tests do not depend on the shipped mission's defaults: a goal behind the
# scripted room's box and a short stationary mapping phase.
OVERRIDES = ["mapping_duration_s=1.5", "goal={x: 1.0, y: 5.5}", "max_speed_mps=0.25"]
COVERED_S = (12.0, 13.5)  # the camera is covered: tracking lost, no pose
PITCH_SPIKE_S = (8.0, 8.4)  # the robot pitches fast: mapping paused, replanning held
WATCHDOG_S = (20.0, 20.5)  # the arbiter's watchdog zeroes the motors


def scenario(mission: Path, **changes):
    from debug.synthetic import Interval, ScriptedScenario

    return ScriptedScenario(str(mission), OVERRIDES, max_duration_s=60.0, camera_covered=Interval(*COVERED_S),
                            pitch_spike=Interval(*PITCH_SPIKE_S), watchdog=Interval(*WATCHDOG_S),
                            camera_size=(32, 24), **changes)


@pytest.fixture(scope="session")
def mission_file(tmp_path_factory) -> Path:
    """A copy of the shipped reach_goal mission, named by the recordings' metadata."""
    path = tmp_path_factory.mktemp("missions") / "reach_goal.yaml"
    shutil.copy(MISSION, path)
    return path


@pytest.fixture(scope="session")
def mission_recording(tmp_path_factory, mission_file) -> Path:
    """A complete reach_goal mission with a covered camera, a pitch spike and a watchdog zero."""
    from debug.synthetic import record_scripted_mission

    path = tmp_path_factory.mktemp("recordings") / "reach_goal.mcap"
    result = record_scripted_mission(path, scenario(mission_file))
    assert result.final_state == "SUCCEEDED", "the scripted mission must complete for these tests"
    return path
