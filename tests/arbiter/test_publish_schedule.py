"""PublishSchedule: the arbiter's and the bridge's common rule for when an output goes out."""

from __future__ import annotations

from robot.publish_schedule import PublishSchedule

MS = 1_000_000


def test_fresh_input_goes_out_at_once_and_restarts_the_period():
    s = PublishSchedule(rate_hz=15.0, check_hz=60.0)  # period 66.7 ms, slack 8.3 ms
    assert s.due(0, fresh=False), "the first check always sends"
    s.sent(0, fresh=False, on_time=True)
    assert not s.due(30 * MS, fresh=False)
    assert s.due(30 * MS, fresh=True)
    s.sent(30 * MS, fresh=True, on_time=True)
    assert s.next_ns == 30 * MS + s.period_ns


def test_a_check_within_half_a_check_period_is_on_time_and_keeps_the_phase():
    s = PublishSchedule(rate_hz=15.0, check_hz=60.0)
    s.sent(0, fresh=False, on_time=True)
    early = s.next_ns - 5 * MS
    assert s.due(early, fresh=False) and not s.due(s.next_ns - 10 * MS, fresh=False)
    s.sent(early, fresh=False, on_time=True)
    assert s.next_ns == 2 * s.period_ns, "the deadline advances by a period, not from the early send"


def test_a_deadline_missed_by_more_than_a_period_restarts_from_now_and_off_schedule_sends_keep_it():
    s = PublishSchedule(rate_hz=15.0, check_hz=60.0)
    s.sent(0, fresh=False, on_time=True)
    late = s.next_ns + s.period_ns + 1
    s.sent(late, fresh=False, on_time=True)
    assert s.next_ns == late + s.period_ns, "no burst of catch-up sends"
    deadline = s.next_ns
    s.sent(late + 10 * MS, fresh=False, on_time=False)  # sent because its meaning changed
    assert s.next_ns == deadline
