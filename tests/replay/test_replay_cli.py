"""`sk8o replay` as a process: it waits for the subscriber and delivers the selected interval."""

from __future__ import annotations

import subprocess
import sys

from bus_collect import Collected  # noqa: E402 - tests/replay is on sys.path (rootdir conftest)

from common.recording import read_messages
from tests.conftest import python_env


def test_sk8o_replay_delivers_the_selected_topic_and_interval(bus, mission_recording):
    collected = Collected(bus)
    msgs = list(read_messages(mission_recording))
    t0 = msgs[0].log_time_ns
    expected = [(r.topic, r.seq) for r in msgs if r.topic == "executive/tree"
                and t0 + 2_000_000_000 <= r.log_time_ns <= t0 + 3_000_000_000]
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "replay", str(mission_recording), "--connect",
                           bus.config.listen[0], "--no-scouting", "--rate", "10", "--start-offset", "2",
                           "--duration", "1", "--topics", "executive/tree"],
                          env=python_env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert f"replayed {len(expected)} messages on 1 topic " in proc.stdout
    assert collected.wait_for(len(expected))
    assert [(t, seq) for t, seq, _, _ in collected.without_clock()] == expected


def test_sk8o_replay_of_a_missing_file_says_so(tmp_path, capsys):
    from sk8o.cli import main as sk8o

    assert sk8o(["replay", str(tmp_path / "none.mcap"), "--no-wait"]) == 2
    assert "no such recording" in capsys.readouterr().err
