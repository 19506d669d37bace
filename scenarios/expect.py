"""A run judged against its scenario's `expect:`; each failed expectation is one line a person can act on.

Two things are never optional: contact with anything (an obstacle, a dropped box, a person) fails the
run, and so does a safety audit with violations (debug/check.py, what `sk8o check` prints) unless the
scenario says `safety_ok: false`. The rest is what the file asks: the outcome and its reason, bounds on
the summary's figures, topics present or absent, messages (with counts, conditions, an order).
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path
from typing import Any

from common.recording import read_messages
from debug.check import check_recording
from scenarios.match import matches

# expect key -> (summary key, unit, how it is named)
_BOUNDS = {
    "sim_time_s": ("sim_time_s", "s", "sim time"),
    "wall_time_s": ("wall_time_s", "s", "wall time"),
    "replans": ("replans", "", "replans"),
    "tracking_lost_s": ("time_tracking_lost_s", "s", "time with tracking lost"),
    "paused_s": ("time_rate_paused_s", "s", "time with mapping paused"),
    "distance_to_goal_m": ("distance_to_goal_m", "m", "final distance to the goal"),
    "path_length_m": ("path_length_m", "m", "path length"),
}
MAX_LISTED = 3


def judge(expect: dict[str, Any], summary: dict[str, Any], recording: str | Path | None) -> list[str]:
    """Every expectation the run failed ([] when it passed)."""
    failures: list[str] = []
    if summary.get("contacts"):
        where = summary.get("contact_xy")
        at = f" at ({where[0]:.2f}, {where[1]:.2f})" if where else ""
        failures.append(f"contact with {summary.get('contact_obstacle') or 'an obstacle'} at "
                        f"t={summary.get('first_contact_s') or 0:.1f} s{at}: contact is never a success")
    result = expect.get("result", "succeeded")
    if summary.get("result") != result:
        reason = summary.get("reason") or "no reason"
        failures.append(f"result: expected {result}, got {summary.get('result')} ({reason})")
    if "reason" in expect and not re.search(expect["reason"], summary.get("reason") or ""):
        failures.append(f"reason: expected to match /{expect['reason']}/, got '{summary.get('reason')}'")
    if "min_clearance_m" in expect:
        clearance = summary.get("min_clearance_m")
        if clearance is None or clearance < float(expect["min_clearance_m"]):
            failures.append(f"min clearance: expected >= {float(expect['min_clearance_m']):.3f} m, got "
                            f"{_number(clearance, 'm')}")
    for key, (field, unit, name) in _BOUNDS.items():
        if key in expect:
            failures.extend(_bounded(name, summary.get(field), expect[key], unit))
    if recording is not None and Path(recording).exists():
        if expect.get("safety_ok", True):
            report = check_recording(recording)
            if report.violations:
                listed = "; ".join(report.violations[:MAX_LISTED])
                more = f" (and {len(report.violations) - MAX_LISTED} more)" if len(report.violations) > MAX_LISTED \
                    else ""
                failures.append(f"safety: {len(report.violations)} violation(s): {listed}{more}")
            elif report.motor_commands == 0:
                failures.append("safety: the recording has no motor commands to audit")
        failures.extend(_messages(expect, recording))
    elif expect.get("safety_ok", True) or expect.get("topics") or expect.get("messages") or expect.get("sequence"):
        failures.append("the run has no recording to check the expectations on")
    return failures


def _number(value: Any, unit: str) -> str:
    if value is None:
        return "none"
    return f"{value:.3f} {unit}".strip() if isinstance(value, float) else f"{value} {unit}".strip()


def _bounded(name: str, value: Any, bound: Any, unit: str) -> list[str]:
    low, high = (None, bound) if not isinstance(bound, dict) else (bound.get("min"), bound.get("max"))
    if value is None:
        return [f"{name}: expected a value, got none"]
    if low is not None and value < low:
        return [f"{name}: expected >= {low} {unit}, got {_number(value, unit)}".replace("  ", " ")]
    if high is not None and value > high:
        return [f"{name}: expected <= {high} {unit}, got {_number(value, unit)}".replace("  ", " ")]
    return []


def _messages(expect: dict[str, Any], recording: str | Path) -> list[str]:
    """Topics present/absent, message counts and order, in one pass over the recording."""
    topics = expect.get("topics", {})
    checks = list(expect.get("messages", []))
    sequence = list(expect.get("sequence", []))
    if not topics and not checks and not sequence:
        return []
    counts: Counter[str] = Counter()
    found = [0] * len(checks)
    first_at: list[int | None] = [None] * len(sequence)
    latest: dict[str, Any] = {}
    wanted = {c["topic"] for c in checks + sequence} | {c["while"]["topic"] for c in checks + sequence if "while" in c}
    for index, rec in enumerate(read_messages(recording)):
        counts[rec.topic] += 1
        if rec.topic not in wanted:
            continue
        msg = rec.try_decode()
        if msg is None:
            continue
        for i, check in enumerate(checks):
            if check["topic"] == rec.topic and _holds(check, msg, latest):
                found[i] += 1
        for i, step in enumerate(sequence):
            if first_at[i] is None and step["topic"] == rec.topic and _holds(step, msg, latest) and \
                    (i == 0 or first_at[i - 1] is not None):
                first_at[i] = index
        latest[rec.topic] = msg
    failures = [f"topic '{t}': expected messages, none recorded" for t in topics.get("present", []) if not counts[t]]
    failures += [f"topic '{t}': expected none, {counts[t]} recorded" for t in topics.get("absent", []) if counts[t]]
    for check, count in zip(checks, found, strict=True):
        bound = check.get("count", {"min": 1})
        low, high = (None, bound) if not isinstance(bound, dict) else (bound.get("min"), bound.get("max"))
        if (low is not None and count < low) or (high is not None and count > high):
            bounds = " and ".join(part for part in (f">= {low}" if low is not None else "",
                                                    f"<= {high}" if high is not None else "") if part)
            failures.append(f"messages: {_describe(check)}: expected {bounds}, got {count}")
    for i, at in enumerate(first_at):
        if at is None:
            before = f" after {_describe(sequence[i - 1])}" if i else ""
            failures.append(f"sequence: no {_describe(sequence[i])}{before}")
            break
    return failures


def _holds(check: dict[str, Any], msg: Any, latest: dict[str, Any]) -> bool:
    if not matches(msg, check.get("where")):
        return False
    during = check.get("while")
    if during is None:
        return True
    state = latest.get(during["topic"])
    return state is not None and matches(state, during.get("where"))


def _describe(check: dict[str, Any]) -> str:
    where = ", ".join(f"{k}={v}" for k, v in (check.get("where") or {}).items())
    text = f"{check['topic']}" + (f" with {where}" if where else "")
    if "while" in check:
        text += f" while {_describe(check['while'])}"
    return text
