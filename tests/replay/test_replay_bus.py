"""Replay on a real bus: order, completeness at 10x, the clock, filters, waiting for subscribers."""

from __future__ import annotations

import threading

from bus_collect import Collected  # noqa: E402 - tests/replay is on sys.path (rootdir conftest)

from bus.node import Node
from bus.replay import Replayer, ReplayError, ReplayOptions
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import read_messages


def recorded(path, start_s: float, duration_s: float):
    msgs = list(read_messages(path))
    t0 = msgs[0].log_time_ns
    lo, hi = t0 + int(start_s * 1e9), t0 + int((start_s + duration_s) * 1e9)
    return [r for r in msgs if lo <= r.log_time_ns <= hi]


def test_replay_at_10x_delivers_every_message_in_recorded_order(bus_pair, mission_recording):
    listener, talker = bus_pair
    collected = Collected(listener)
    expected = recorded(mission_recording, 11.0, 4.0)
    node = Node("replay", talker)
    replayer = Replayer(node, mission_recording, ReplayOptions(rate=10.0, start_offset_s=11.0, duration_s=4.0))
    stats = replayer.run()
    assert collected.wait_for(len(expected))
    got = collected.without_clock()
    assert stats.published == len(expected)
    assert [(g[0], g[1], g[2], g[3]) for g in got] == [
        (r.topic, r.seq, r.publish_time_ns, r.data) for r in expected]
    replayer.close()
    node.close()


def test_replay_publishes_recorded_clock_before_each_instant(bus_pair, mission_recording):
    listener, talker = bus_pair
    collected = Collected(listener)
    node = Node("replay", talker)
    replayer = Replayer(node, mission_recording, ReplayOptions(rate=20.0, duration_s=1.0,
                                                               topics=["executive/tree"]))
    stats = replayer.run()
    assert collected.wait_for(stats.published)
    items = collected.items
    trees = [i for i, it in enumerate(items) if it[0] == "executive/tree"]
    assert trees
    for index in trees:
        clock = [it for it in items[:index] if it[0] == "clock"][-1]
        tick = m.ClockTick.FromString(clock[3])
        assert tick.now.ToNanoseconds() == items[index][2] and tick.rate == 20.0
    assert {it[0] for it in items} == {"clock", "executive/tree"}
    replayer.close()
    node.close()


def test_replay_paused_publishes_only_stepped_messages(bus_pair, mission_recording):
    listener, talker = bus_pair
    collected = Collected(listener)
    node = Node("replay", talker)
    replayer = Replayer(node, mission_recording, ReplayOptions(start_paused=True, topics=["cmd/auto"]))
    runner = threading.Thread(target=replayer.run, daemon=True)
    runner.start()
    for _ in range(3):
        replayer.step()
    assert collected.wait_for(3)
    replayer.stop()
    runner.join(5.0)
    assert not runner.is_alive()
    assert [it[1] for it in collected.without_clock()] == [1, 2, 3]
    replayer.close()
    node.close()


def test_replay_without_subscriber_says_nobody_listens(bus, mission_recording):
    node = Node("replay", bus)
    replayer = Replayer(node, mission_recording, ReplayOptions(wait_for_subscribers_s=0.2, topics=["cmd/auto"]))
    try:
        replayer.run()
    except ReplayError as exc:
        assert "no subscriber" in str(exc)
    else:
        raise AssertionError("replay started with nobody listening")
    finally:
        replayer.close()
        node.close()


def test_replay_rejects_a_non_positive_rate(bus, mission_recording):
    node = Node("replay", bus)
    try:
        Replayer(node, mission_recording, ReplayOptions(rate=0.0))
    except ReplayError as exc:
        assert "--rate" in str(exc)
    else:
        raise AssertionError("rate 0 accepted")
    finally:
        node.close()


def test_node_on_replayed_time_follows_the_recorded_clock(bus_pair, mission_recording):
    from bus.replay import follow_clock
    from common.clock import ReplayClock

    listener, talker = bus_pair
    clock = ReplayClock()
    follower = Node("executive", listener, clock=clock)
    follow_clock(follower, clock)
    reached = threading.Event()
    node = Node("replay", talker)
    replayer = Replayer(node, mission_recording, ReplayOptions(rate=20.0, start_offset_s=2.0, duration_s=2.0,
                                                               topics=["cmd/auto"]))
    stats = replayer.run()
    # The follower's timers run on the replayed clock: a deadline at the last replayed instant is met.
    give_up = threading.Timer(10.0, reached.set)
    give_up.start()
    assert clock.wait_until(stats.last_log_time_ns, reached)
    give_up.cancel()
    assert clock.now_ns() == stats.last_log_time_ns
    replayer.close()
    node.close()
    follower.close()


def test_replay_loops_until_stopped(bus_pair, mission_recording):
    listener, talker = bus_pair
    collected = Collected(listener)
    node = Node("replay", talker)
    replayer = Replayer(node, mission_recording, ReplayOptions(rate=50.0, loop=True, duration_s=1.0,
                                                               topics=["executive/tree"]))
    runner = threading.Thread(target=replayer.run, daemon=True)
    runner.start()
    per_pass = sum(1 for r in recorded(mission_recording, 0.0, 1.0) if r.topic == "executive/tree")
    assert collected.wait_for(2 * per_pass + 1)
    replayer.stop()
    runner.join(5.0)
    seqs = [it[1] for it in collected.without_clock()]
    assert seqs[:per_pass] == seqs[per_pass:2 * per_pass]  # the second pass starts again at the start
    assert replayer.stats.loops >= 2
    replayer.close()
    node.close()
