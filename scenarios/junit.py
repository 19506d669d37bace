"""Scenario runs as JUnit XML, the one test-report format GitLab, Jenkins and GitHub all read.

One <testsuite> per scenario (its variations are its test cases), so CI groups the runs the way the
scenario files do; a FAILED run is a <failure> (the run happened, an expectation did not hold), an
ERROR run an <error> (the run could not happen), which is the distinction CI views draw. The key
figures and the file paths go into <system-out>, with the picture as a GitLab/Jenkins attachment.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

from scenarios.figures import KEY_FIGURES, figure, variation_text
from scenarios.results import ERROR, FAILED, PASSED, RunResult

# Characters XML 1.0 cannot hold even escaped (a stray control code in an error message would
# otherwise make the whole file unreadable to CI).
_NOT_XML = re.compile("[^\u0009\u000a\u000d\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _text(value: object) -> str:
    return _NOT_XML.sub("\ufffd", str(value))


def _seconds(value: float) -> str:
    return f"{max(0.0, float(value)):.3f}"


def _outcome(result: RunResult) -> str:
    """PASSED, FAILED or ERROR; anything else is an ERROR (a report must not call it a pass)."""
    return result.outcome if result.outcome in (PASSED, FAILED) else ERROR


def _system_out(result: RunResult) -> str:
    lines = [f"outcome: {result.outcome}", f"file: {result.file}", f"variation: {variation_text(result.variation)}"]
    if result.worker:
        lines.append(f"worker: {result.worker}")
    lines += [f"{key}: {figure(result.summary, key)}" for key, _ in KEY_FIGURES]
    lines += [f"{name}: {path}" for name, path in (("recording", result.recording), ("picture", result.picture))
              if path]
    if result.picture:
        lines.append(f"[[ATTACHMENT|{result.picture}]]")
    return "\n".join(lines)


def _testcase(suite: ET.Element, result: RunResult) -> None:
    case = ET.SubElement(suite, "testcase", classname=_text(result.scenario), name=_text(result.run_id),
                         time=_seconds(result.wall_s), file=_text(result.file))
    outcome = _outcome(result)
    if outcome != PASSED:
        default = "an expectation failed" if outcome == FAILED else "the run could not happen"
        first = result.failures[0].splitlines()[0] if result.failures and result.failures[0] else default
        tag, kind = ("failure", "expectation") if outcome == FAILED else ("error", "error")
        problem = ET.SubElement(case, tag, message=_text(first), type=kind)
        problem.text = _text("\n".join(result.failures) or default)
    ET.SubElement(case, "system-out").text = _text(_system_out(result))


def _counts(results: list[RunResult]) -> dict[str, str]:
    outcomes = [_outcome(r) for r in results]
    return {"tests": str(len(results)), "failures": str(outcomes.count(FAILED)),
            "errors": str(outcomes.count(ERROR)), "skipped": "0"}


def write_junit(results: list[RunResult], path: str | Path, suite_name: str = "sk8o",
                total_wall_s: float | None = None) -> Path:
    """Write ``results`` to ``path`` as JUnit XML; scenarios keep the order they first appear in.

    ``total_wall_s`` is the suite's elapsed time (runs in parallel overlap, so it is not their sum);
    without it the sum of the runs' times is written.
    """
    by_scenario: dict[str, list[RunResult]] = {}
    for result in results:
        by_scenario.setdefault(result.scenario, []).append(result)
    total = sum(r.wall_s for r in results) if total_wall_s is None else total_wall_s
    root = ET.Element("testsuites", {"name": _text(suite_name), "time": _seconds(total), **_counts(results)})
    for scenario, runs in by_scenario.items():
        attrib = {"name": _text(scenario), "time": _seconds(sum(r.wall_s for r in runs)), **_counts(runs)}
        suite = ET.SubElement(root, "testsuite", attrib)
        files = sorted({r.file for r in runs if r.file})
        if files:
            props = ET.SubElement(suite, "properties")
            for file in files:
                ET.SubElement(props, "property", name="file", value=_text(file))
        for run in runs:
            _testcase(suite, run)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tree = ET.ElementTree(root)
    ET.indent(tree)
    tree.write(out, encoding="utf-8", xml_declaration=True)
    return out
