"""The safety and contact audit of a recording, from the simulator or from the robot.

One pass over the file feeds the product's own safety auditor (skills/safety_rules.py: limits, no
motion while tracking is not OK or on a stale pose, none after the mission ended, the blind-retrace
exception) and, where the recording holds the simulator's truth, every contact of the robot with
an obstacle. A recording passes when it has motor commands to judge, none breaks a rule, and no
contact is recorded. Without `sim/truth` (a robot recording) contact is unknown, and said so.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import RecordingError, read_messages
from debug.inspect import contact_text
from skills.safety_rules import AUDITED_TOPICS, SafetyAuditor

MAX_LISTED = 20  # violations and contacts printed; the count is always complete


@dataclass
class CheckReport:
    path: str
    motor_commands: int = 0
    violations: list[str] = field(default_factory=list)
    simulated: bool = False  # sim/truth recorded: contacts are known
    contacts: list[str] = field(default_factory=list)  # each onset, "at T s, what and where"
    result: str = "UNKNOWN"  # the last mission status in the file
    unreadable: int = 0  # messages of the audited topics whose bytes do not parse

    @property
    def passed(self) -> bool:
        return self.motor_commands > 0 and not self.violations and not self.contacts

    def to_json(self) -> dict:
        return {**asdict(self), "passed": self.passed}


def check_recording(path: str | Path) -> CheckReport:
    """Audit ``path``; a RecordingError when it is not a readable recording."""
    report = CheckReport(str(path))
    auditor = SafetyAuditor()
    in_contact = False
    start_ns: int | None = None
    for rec in read_messages(path, topics=[*AUDITED_TOPICS, "sim/truth"]):
        start_ns = rec.log_time_ns if start_ns is None else start_ns
        msg = rec.try_decode()
        if msg is None:
            report.unreadable += 1
            continue
        if rec.topic == "sim/truth":
            report.simulated = True
            if msg.in_collision and not in_contact:
                report.contacts.append(f"at {(rec.log_time_ns - start_ns) / 1e9:.2f} s, {contact_text(msg)}")
            in_contact = msg.in_collision
            continue
        if rec.topic == "cmd/motors":
            report.motor_commands += 1
        elif rec.topic == "executive/status":
            report.result = m.MissionStatus.State.Name(msg.state)
        auditor.offer(rec.topic, msg, rec.log_time_ns)
    report.violations = auditor.violations
    return report


def format_report(r: CheckReport) -> str:
    """A few lines a person reads: verdict first, then what broke, at most MAX_LISTED of each."""
    verdict = "PASS" if r.passed else "FAIL"
    lines = [f"{verdict}  {r.path}  (mission {r.result})"]
    if r.motor_commands == 0:
        lines.append("  safety   nothing to judge: the recording has no cmd/motors messages")
    elif r.violations:
        lines.append(f"  safety   {len(r.violations)} of {r.motor_commands} motor commands break a rule:")
        lines += [f"           {v}" for v in r.violations[:MAX_LISTED]]
        if len(r.violations) > MAX_LISTED:
            lines.append(f"           ... and {len(r.violations) - MAX_LISTED} more")
    else:
        lines.append(f"  safety   ok: {r.motor_commands} motor commands, none breaks a rule")
    if not r.simulated:
        lines.append("  contact  not known: no sim/truth in the recording (a robot recording)")
    elif r.contacts:
        lines.append(f"  contact  {len(r.contacts)} contact(s) with obstacles:")
        lines += [f"           {c}" for c in r.contacts[:MAX_LISTED]]
    else:
        lines.append("  contact  none (the simulator's truth is recorded)")
    if r.unreadable:
        lines.append(f"  note     {r.unreadable} messages of the audited topics did not parse and were skipped")
    return "\n".join(lines)


def reports_json(reports: list[CheckReport]) -> str:
    return json.dumps([r.to_json() for r in reports], indent=1)


__all__ = ["CheckReport", "RecordingError", "check_recording", "format_report", "reports_json"]
