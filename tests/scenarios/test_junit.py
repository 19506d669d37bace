"""The JUnit file parses back into the suites, cases, failures and errors CI views count."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from scenarios.junit import write_junit
from scenarios.results import ERROR, FAILED, PASSED, RunResult


def _results() -> list[RunResult]:
    summary = {"result": "SUCCESS", "reason": "goal reached", "success": True, "sim_time_s": 31.25,
               "path_length_m": 4.5, "distance_to_goal_m": 0.08, "min_clearance_m": None, "contacts": 0,
               "replans": 2, "safety_violations": []}
    return [
        RunResult("crossing[seed=1]", "crossing", "missions/scenarios/crossing.yaml", {"seed": 1}, PASSED,
                  summary=summary, recording="/runs/crossing[seed=1].mcap", picture="/runs/crossing[seed=1].png",
                  wall_s=12.5, worker="pid 41"),
        RunResult("crossing[seed=2]", "crossing", "missions/scenarios/crossing.yaml", {"seed": 2}, FAILED,
                  failures=["contacts: 1 contact with box 'crate' at 12.4 s (expected 0)",
                            "distance_to_goal_m: 0.9 > 0.2"], summary={**summary, "success": False}, wall_s=10.0),
        RunResult("door", "door", "missions/scenarios/door.yaml", outcome=ERROR,
                  failures=["world 'nowhere' not found\nsearched: sim/worlds"], wall_s=0.25),
        RunResult("crossing[seed=3]", "crossing", "missions/scenarios/crossing.yaml", {"seed": 3}, FAILED,
                  failures=[], wall_s=1.0),
        RunResult("odd <&> \x1b[31m", "odd & <name>", "odd.yaml", outcome="crashed", failures=["bad \x00 byte"]),
    ]


def test_one_suite_per_scenario_one_case_per_run_with_counts(tmp_path):
    path = write_junit(_results(), tmp_path / "reports" / "junit.xml", suite_name="sk8o scenarios",
                       total_wall_s=15.0)
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    assert (root.get("name"), root.get("tests"), root.get("failures"), root.get("errors"), root.get("time")) == \
        ("sk8o scenarios", "5", "2", "2", "15.000")
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["crossing", "door", "odd & <name>"]
    crossing = suites[0]
    assert (crossing.get("tests"), crossing.get("failures"), crossing.get("errors"), crossing.get("skipped"),
            crossing.get("time")) == ("3", "2", "0", "0", "23.500")
    assert [p.get("value") for p in crossing.iter("property")] == ["missions/scenarios/crossing.yaml"]
    cases = crossing.findall("testcase")
    assert [(c.get("classname"), c.get("name"), c.get("time")) for c in cases] == [
        ("crossing", "crossing[seed=1]", "12.500"), ("crossing", "crossing[seed=2]", "10.000"),
        ("crossing", "crossing[seed=3]", "1.000")]
    assert cases[0].find("failure") is None and cases[0].find("error") is None


def test_failures_errors_and_the_figures_in_system_out(tmp_path):
    root = ET.parse(write_junit(_results(), tmp_path / "junit.xml")).getroot()
    assert root.get("name") == "sk8o" and root.get("time") == "23.750", "without a total, the runs' sum"
    case = {c.get("name"): c for c in root.iter("testcase")}

    passed = case["crossing[seed=1]"].findtext("system-out")
    for line in ("result: SUCCESS", "reason: goal reached", "success: yes", "sim_time_s: 31.250",
                 "distance_to_goal_m: 0.080", "min_clearance_m: -", "time_tracking_lost_s: -", "replans: 2",
                 "safety_violations: 0", "worker: pid 41", "variation: seed=1",
                 "recording: /runs/crossing[seed=1].mcap", "picture: /runs/crossing[seed=1].png",
                 "[[ATTACHMENT|/runs/crossing[seed=1].png]]"):
        assert line in passed.splitlines(), line

    failure = case["crossing[seed=2]"].find("failure")
    assert failure.get("message") == "contacts: 1 contact with box 'crate' at 12.4 s (expected 0)"
    assert failure.get("type") == "expectation"
    assert failure.text.splitlines() == ["contacts: 1 contact with box 'crate' at 12.4 s (expected 0)",
                                         "distance_to_goal_m: 0.9 > 0.2"]
    assert "recording:" not in case["crossing[seed=2]"].findtext("system-out")
    assert case["crossing[seed=3]"].find("failure").get("message") == "an expectation failed"

    error = case["door"].find("error")
    assert case["door"].find("failure") is None
    assert error.get("message") == "world 'nowhere' not found"
    assert error.text == "world 'nowhere' not found\nsearched: sim/worlds"
    assert "result: -" in case["door"].findtext("system-out").splitlines()


def test_names_are_escaped_and_an_unknown_outcome_is_an_error(tmp_path):
    path = write_junit(_results(), tmp_path / "junit.xml")
    root = ET.parse(path).getroot()  # control characters replaced: the file still parses
    odd = root.findall("testsuite")[2]
    assert odd.get("errors") == "1" and odd.get("failures") == "0"
    case = odd.find("testcase")
    assert case.get("name") == "odd <&> \ufffd[31m"
    assert case.find("error").get("message") == "bad \ufffd byte"
    assert "<&>" not in path.read_text(encoding="utf-8")


def test_no_runs_is_an_empty_but_valid_file(tmp_path):
    root = ET.parse(write_junit([], tmp_path / "junit.xml")).getroot()
    assert (root.get("tests"), root.get("failures"), root.get("errors"), len(root)) == ("0", "0", "0", 0)
