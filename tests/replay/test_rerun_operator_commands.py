"""`sk8o rerun` tells apart operator commands of several senders (each numbers its own from 1), and
`sk8o inspect` shows the commands, the executive's verdicts and each node's diagnostics."""

from __future__ import annotations

from bus_schemas import sk8o_msgs_pb2 as m
from debug.inspect import format_inspection, inspect_recording
from debug.rerun import rerun_recording
from tests.sim.test_sim_operator import Operator, runner  # noqa: F401 - the fixture

S = m.MissionStatus
C = m.OperatorCommand


def test_commands_from_two_operator_tools_rerun_at_the_ticks_they_were_applied(runner, endpoint):  # noqa: F811
    r, box, th = runner
    first, second = Operator(endpoint), Operator(endpoint)
    try:
        first.wait(lambda s: s.state == S.RUNNING)
        _, seq1, verdict = first.send(C.PAUSE, "one")
        assert verdict.state == S.PAUSED
        _, seq2, verdict = second.send(C.RESUME)
        assert verdict.state == S.RUNNING
        _, seq3, verdict = first.send(C.PAUSE, "two")
        _, seq4, verdict = second.send(C.ABORT, "done")
        assert (seq1, seq2, seq3, seq4) == (1, 1, 2, 2)  # the sequence numbers alone collide
        th.join(20)
        assert not th.is_alive()
    finally:
        first.close()
        second.close()
    r.close()
    report = rerun_recording(r.cfg.record)
    assert report.missing_inputs == 0
    assert report.divergent_ticks == 0, report.first
    assert report.recorded_result == report.rerun_result == "ABORTED"

    ins = inspect_recording(r.cfg.record)
    operator = [e.text for e in ins.events if e.kind == "operator"]
    assert operator[:2] == ["pause from test operator: one", "command applied: paused"]
    assert "resume from test operator" in operator and "command applied: aborted" in operator
    assert [d["node"] for d in ins.diagnostics] == ["arbiter", "executive", "perception", "sim"]
    assert next(d for d in ins.diagnostics if d["node"] == "executive")["received"] == 4  # the commands
    assert "node (last report)" in format_inspection(ins)
