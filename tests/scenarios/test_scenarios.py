"""The project's own scenarios, run by the product: `sk8o test missions/scenarios --junit --report`.

The command runs every scenario file (two processes, 320x240, each file's own pose source: the
simulator's truth for decisions, SLAM where the scenario is about tracking) and judges each run by its
file's `expect:`, zero contact and a clean safety audit. These tests read what the command wrote: its
exit status, the JUnit XML (one test per run, so a failing scenario is named with its failed
expectations) and the HTML report, opened in headless Chromium. The full-resolution SLAM versions run
with `python3 -m pytest -m slow tests/scenarios` and in `python3 benchmarks/missions.py`.
"""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from scenarios.expand import RunOptions
from scenarios.suite import load_suite, run_suite
from tests.conftest import REPO, python_env
from tests.scenarios.conftest import SCENARIOS

RUN_IDS = [spec.run_id for spec in load_suite([SCENARIOS]).specs]


@pytest.fixture(scope="module")
def cases(shipped_suite):
    assert shipped_suite.junit.exists(), shipped_suite.stderr[-3000:]
    return {case.get("name"): case for case in ET.parse(shipped_suite.junit).getroot().iter("testcase")}


@pytest.mark.parametrize("run_id", RUN_IDS)
def test_each_scenario_run_meets_its_expectations(cases, run_id):
    case = cases[run_id]
    problems = [f"{p.tag}: {p.get('message')}\n{p.text}" for p in case if p.tag in ("failure", "error")]
    assert not problems, "\n".join(problems)


def test_the_command_passes_and_reports_every_run(shipped_suite, cases):
    status, stderr, report = shipped_suite.status, shipped_suite.stderr, shipped_suite.report
    assert status == 0, stderr[-3000:]
    assert sorted(cases) == sorted(RUN_IDS)
    assert f"{len(RUN_IDS)} run(s): {len(RUN_IDS)} passed, 0 failed, 0 error(s)" in stderr
    assert "Traceback" not in stderr
    assert report.exists()


def test_the_report_opens_in_chromium_with_every_run_and_picture(shipped_suite):
    from tests import webdriver
    from tests.scenarios.report_browser import check_report_in_browser

    if webdriver.missing():
        pytest.skip(webdriver.missing())
    page = check_report_in_browser(shipped_suite.report)
    assert sorted(page["run_ids"]) == sorted(RUN_IDS)
    assert set(page["outcomes"]) == {"passed"}
    assert page["images"] == len(RUN_IDS) and page["images_broken"] == []
    assert page["links_broken"] == [] and page["anchors_broken"] == [] and page["external"] == []
    assert all(rate == 1.0 for rate in page["success_rates"].values()), page["success_rates"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["thesis_lab", "blocked_route", "corridor_door", "chair_legs", "fast_spin",
                                  "hall_far_side"])
def test_full_resolution_with_slam(tmp_path, name):
    specs = load_suite([SCENARIOS / f"{name}.yaml"], RunOptions(resolution=(640, 480), pose_source="slam")).specs
    for result in run_suite(specs, tmp_path):
        assert result.passed, result.failures


def test_a_failing_expectation_fails_the_command_with_the_reason_in_the_junit(tmp_path):
    """The same command on a scenario whose expectation cannot hold: exit 1, the failure named."""
    path = tmp_path / "s.yaml"
    path.write_text(f"scenario: {{name: too_quick}}\nmission: {(REPO / 'missions' / 'reach_goal.yaml').as_posix()}\n"
                    "world: lab\nrun: {pose_source: truth, resolution: 160x120, max_sim_s: 60}\n"
                    "expect: {result: succeeded, sim_time_s: 5.0}\n", encoding="utf-8")
    junit = tmp_path / "out.xml"
    done = subprocess.run([sys.executable, "-m", "sk8o.cli", "test", str(path), "-j", "1", "--out", str(tmp_path),
                           "--junit", str(junit)], capture_output=True, text=True, env=python_env(), cwd=tmp_path,
                          timeout=300)
    assert done.returncode == 1, done.stderr
    (failure,) = ET.parse(junit).getroot().iter("failure")
    assert "sim time: expected <= 5.0 s" in (failure.get("message") or "")
    rerun = subprocess.run([sys.executable, "-m", "sk8o.cli", "test", str(path), "--rerun-failed", "--list",
                            "--out", str(tmp_path)], capture_output=True, text=True, env=python_env(), cwd=tmp_path,
                           timeout=120)
    assert rerun.returncode == 0 and rerun.stdout.startswith("too_quick "), rerun.stdout + rerun.stderr
