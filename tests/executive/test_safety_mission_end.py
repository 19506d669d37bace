"""After the mission ends the motors must be at zero within one control period of the final status.

Across processes the recorder may receive the final status before the last command the arbiter sent
before it (or in the same period, with the zero still in flight): that is not motion after the end.
"""

from __future__ import annotations

from bus_schemas import sk8o_msgs_pb2 as m
from skills.safety_rules import STOP_AFTER_END_S, SafetyAuditor

END_NS = 10_000_000_000


def _tracked(auditor: SafetyAuditor, at_ns: int) -> None:
    pose = m.SlamPose()
    pose.timestamp.FromNanoseconds(at_ns)
    auditor.offer("slam/tracking", m.TrackingStatus(state=m.TrackingStatus.OK), at_ns)
    auditor.offer("slam/pose", pose, at_ns)


def _moving(auditor: SafetyAuditor, sent_ns: int, received_ns: int) -> None:
    cmd = m.MotorCommand(speed_mps=0.2, mode=m.MotorCommand.AUTO)
    cmd.timestamp.FromNanoseconds(sent_ns)
    auditor.offer("cmd/motors", cmd, received_ns)


def _ended(auditor: SafetyAuditor) -> None:
    status = m.MissionStatus(state=m.MissionStatus.SUCCEEDED)
    status.timestamp.FromNanoseconds(END_NS)
    auditor.offer("executive/status", status, END_NS + 1_000_000)


def test_a_command_sent_before_the_end_but_recorded_after_it_is_not_motion_after_the_end():
    auditor = SafetyAuditor()
    _tracked(auditor, END_NS - 50_000_000)
    _ended(auditor)
    _moving(auditor, END_NS - 5_000_000, END_NS + 2_000_000)
    _moving(auditor, END_NS + int(STOP_AFTER_END_S * 1e9) - 1_000_000, END_NS + 70_000_000)
    assert auditor.violations == []


def test_motion_later_than_one_control_period_after_the_end_is_a_violation():
    auditor = SafetyAuditor()
    _tracked(auditor, END_NS - 50_000_000)
    _ended(auditor)
    _moving(auditor, END_NS + int(STOP_AFTER_END_S * 1e9) + 5_000_000, END_NS + 80_000_000)
    assert len(auditor.violations) == 1 and "after the mission ended" in auditor.violations[0]
