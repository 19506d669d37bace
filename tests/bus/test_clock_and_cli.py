"""Timers run on the node's clock; the CLI's exit-status convention for misuse and missing inputs."""

from __future__ import annotations

import subprocess
import sys
import threading

import pytest

from bus import Node, SimClock
from tests.conftest import python_env


def test_timer_on_sim_clock_fires_once_per_simulated_period(bus):
    clock = SimClock()
    node = Node("timed", bus, clock=clock)
    fired: list[int] = []
    enough = threading.Event()

    def tick() -> None:
        fired.append(clock.now_ns())
        if len(fired) == 15:
            enough.set()

    node.every(1 / 15, tick)
    assert not enough.is_set()
    for _ in range(15):
        clock.advance_s(1 / 15)
    assert enough.wait(10)
    assert fired == sorted(fired) and len(fired) == 15
    assert fired[-1] >= 10 ** 9 - 10 and fired[0] >= 10 ** 9 // 15 - 10
    node.close()


def test_sim_clock_refuses_to_go_back():
    clock = SimClock(5)
    try:
        clock.set_ns(4)
    except ValueError as exc:
        assert "back" in str(exc)
    else:
        raise AssertionError("clock went back")


@pytest.mark.parametrize("argv", [["plot", "x.mcap"], ["inspect", "x.mcap"], ["validate", "x.yaml"],
                                  ["show", "x.yaml"], ["sim", "x.yaml"], ["mission", "goal", "1"]])
def test_a_missing_input_or_misuse_is_one_line_and_exit_2(argv, tmp_path):
    """The exit-status convention (sk8o/cli.py): 2 when the command could not do what was asked."""
    r = subprocess.run([sys.executable, "-m", "sk8o.cli", *argv], env=python_env(), cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and r.stderr.strip()
    assert not list(tmp_path.iterdir()), "nothing is left behind"


def test_help_lists_every_command():
    r = subprocess.run([sys.executable, "-m", "sk8o.cli", "--help"], env=python_env(),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0
    for name in ("record", "topics", "echo", "version", "sim", "run", "replay", "inspect", "rerun"):
        assert name in r.stdout
