"""RunFaults: what a lockstep run lets through when nodes die, topics drop or lag, and clocks skew."""

from __future__ import annotations

import pytest

from sim.faults import RunFaults

S = 1_000_000_000


def test_a_dropped_topic_is_lost_and_counted_for_its_window_only():
    f = RunFaults()
    f.drop("slam/pose", now_ns=1 * S, for_ns=2 * S)
    assert not f.route("perception", "slam/pose", "m", 1 * S, True, now_ns=2 * S)
    assert f.route("perception", "slam/tracking", "m", 1 * S, True, now_ns=2 * S)
    assert f.route("perception", "slam/pose", "m", 3 * S, True, now_ns=3 * S)
    assert f.counts() == {"dropped slam/pose": 1}


def test_a_delayed_topic_comes_out_later_in_order_with_its_own_stamps():
    f = RunFaults()
    f.delay("map/grid", by_ns=S // 2, now_ns=0, for_ns=None)
    for k in range(3):
        assert not f.route("perception", "map/grid", f"grid{k}", k * S // 10, True, now_ns=k * S // 10)
    assert f.due(S // 2 - 1) == []
    out = f.due(S)
    assert [h.msg for h in out] == ["grid0", "grid1", "grid2"]
    assert [h.stamp_ns for h in out] == [0, S // 10, 2 * S // 10]
    assert f.counts() == {"delayed map/grid": 3}


def test_kill_restart_and_skew_are_per_node():
    f = RunFaults()
    f.kill("perception")
    assert not f.alive("perception") and f.alive("executive")
    f.restart("perception")
    assert f.alive("perception") and f.take_restarted() == ["perception"] and f.take_restarted() == []
    f.skew("arbiter", by_ns=-S, now_ns=0, for_ns=S)
    assert f.skew_ns("arbiter", S // 2) == -S and f.skew_ns("arbiter", S) == 0 and f.skew_ns("executive", 0) == 0


def test_cover_extends_and_ends():
    f = RunFaults()
    f.cover(now_ns=S, for_ns=S)
    f.cover(now_ns=S, for_ns=S // 2)  # a shorter second cover does not shorten the first
    assert f.covered(S) and f.covered(2 * S - 1) and not f.covered(2 * S)


def test_faults_a_run_cannot_have_are_refused_with_the_choices():
    f = RunFaults()
    with pytest.raises(ValueError, match="expected one of perception, executive, arbiter"):
        f.kill("sim")
    with pytest.raises(ValueError, match="cannot be dropped or delayed"):
        f.drop("cmd/auto", 0, None)
    with pytest.raises(ValueError, match="positive"):
        f.delay("slam/pose", 0, 0, None)
