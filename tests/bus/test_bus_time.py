"""BusTime: watchers of the bus log at the bus's time base (a sim's or replay's `clock`), not their own."""

from __future__ import annotations

from bus.bus_time import MAX_CARRY_S, BusTime
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import SimClock


class Monotonic:
    def __init__(self) -> None:
        self.ns = 10**12

    def __call__(self) -> int:
        return self.ns


def tick(now_s: float, rate: float = 1.0, paused: bool = False) -> bytes:
    t = m.ClockTick(rate=rate, paused=paused)
    t.now.FromNanoseconds(int(now_s * 1e9))
    return t.SerializeToString()


def test_without_a_clock_topic_it_is_the_nodes_own_clock():
    own = SimClock(123_000)
    bt = BusTime(own)
    bt.observe("slam/pose", b"\x00")
    assert not bt.following and bt.now_ns() == 123_000


def test_a_tick_sets_the_time_and_the_wall_carries_it_at_the_ticks_rate_for_a_short_while():
    mono = Monotonic()
    bt = BusTime(SimClock(0), monotonic_ns=mono)
    bt.observe("clock", tick(5.0, rate=2.0))
    assert bt.following and bt.now_ns() == 5_000_000_000
    mono.ns += 50_000_000  # 50 ms of wall at rate 2: 100 ms of bus time
    assert bt.now_ns() == 5_100_000_000
    mono.ns += 10**10  # the ticks stopped: time does not run on past the carry limit
    assert bt.now_ns() == 5_000_000_000 + int(2.0 * MAX_CARRY_S * 1e9)


def test_lockstep_and_paused_ticks_are_not_carried_and_time_never_runs_backwards_on_jitter():
    mono = Monotonic()
    bt = BusTime(SimClock(0), monotonic_ns=mono)
    bt.observe("clock", tick(3.0, rate=0.0))  # lockstep: as fast as the consumers answer
    mono.ns += 10**8
    assert bt.now_ns() == 3_000_000_000
    bt.observe("clock", tick(4.0, rate=1.0))
    mono.ns += 10**8
    assert bt.now_ns() == 4_100_000_000
    bt.observe("clock", tick(4.05, paused=True))  # a little behind what was carried: hold, not back
    assert bt.now_ns() == 4_100_000_000


def test_a_replay_that_loops_back_restarts_the_time_there():
    mono = Monotonic()
    bt = BusTime(SimClock(0), monotonic_ns=mono)
    bt.observe("clock", tick(60.0, rate=0.0))
    assert bt.now_ns() == 60_000_000_000
    bt.observe("clock", tick(0.5, rate=0.0))
    assert bt.now_ns() == 500_000_000


def test_a_garbled_tick_leaves_the_time_base_as_it_was():
    bt = BusTime(SimClock(7))
    bt.observe("clock", b"\xff\xff\xff")
    assert not bt.following and bt.now_ns() == 7
