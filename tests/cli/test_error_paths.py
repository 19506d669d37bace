"""What a user sees when a command is given a wrong input: one line on stderr and exit status 2.

Commands run in-process through `sk8o.cli.main` (argparse errors end in SystemExit(2) there as in a
shell); the bus commands and the one that printed a traceback run as real processes on isolated
Zenoh sessions.
"""

from __future__ import annotations

import math
import signal
import subprocess
import sys

import pytest

from sk8o.cli import main
from tests.conftest import REPO, python_env

MISSION = str(REPO / "missions" / "reach_goal.yaml")


@pytest.fixture(autouse=True)
def _keep_signal_handlers():
    """Some commands install SIGINT/SIGTERM handlers; pytest keeps its own."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, handler in saved.items():
        signal.signal(s, handler)


def _sk8o(argv: list[str], capsys) -> tuple[int, str]:
    """Exit status and stderr of one in-process run."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    return code, capsys.readouterr().err


def _sk8o_process(*argv: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sk8o.cli", *argv], env=python_env(), capture_output=True,
                          text=True, timeout=timeout)


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# --- a missing input file ---------------------------------------------------------------------

MISSING_FILE = [
    ["validate", "{yaml}"],
    ["show", "{yaml}"],
    ["sim", "{yaml}", "--no-record"],
    ["inspect", "{mcap}"],
    ["check", "{mcap}"],
    ["rerun", "{mcap}"],
    ["plot", "{mcap}"],
    ["replay", "{mcap}", "--no-scouting"],
    ["view", "{mcap}", "--no-scouting", "--port", "0", "--no-tree-page"],
    ["tree", "{mcap}", "--no-scouting", "--port", "0"],
    ["slam-eval", "{mcap}"],
    ["slam-vocab", "{mcap}", "-o", "{out}"],
    ["record", "--recover", "{mcap}", "-o", "{out}"],
    ["run", "{yaml}", "--config", "{yaml}"],
    ["run", MISSION, "--config", "{yaml}"],
    ["bridge", "--config", "{yaml}"],
    ["node", "arbiter", "--config", "{yaml}"],
    ["node", "camera", "--config", "{yaml}"],
    ["node", "sim", "--world", "{yaml}", "--no-scouting"],
    ["realsense", "--recording", "{db3}"],
    ["realsense", "--write-sim", "{out}", "--world", "{yaml}"],
    ["sim-render", "{yaml}"],
    ["schema", "--check", "{yaml}"],
    ["topics", "--bus-config", "{yaml}"],
    ["topics", "--connect", "tls/127.0.0.1:7447", "--tls-root-ca", "{yaml}", "--tls-cert", "{yaml}",
     "--tls-key", "{yaml}"],
]


@pytest.mark.parametrize("argv", MISSING_FILE, ids=lambda a: " ".join(a[:2]))
def test_a_missing_input_file_is_one_line_naming_it_and_status_2(argv, tmp_path, capsys):
    names = {"yaml": tmp_path / "missing.yaml", "mcap": tmp_path / "missing.mcap",
             "db3": tmp_path / "missing.db3", "out": tmp_path / "out" / "file"}
    code, err = _sk8o([a.format(**names) for a in argv], capsys)
    line = _one_line(err)
    assert code == 2, err
    assert "missing." in line


# --- something that is not a recording, given as one ---------------------------------------------

NOT_A_RECORDING = [
    ["rerun", "{file}"],
    ["plot", "{file}", "-o", "{out}"],
    ["replay", "{file}", "--no-scouting"],
    ["view", "{file}", "--no-scouting", "--port", "0", "--no-tree-page"],
    ["record", "--recover", "{file}", "-o", "{out}"],
    ["slam-eval", "{file}"],
    ["inspect", "{file}"],
    ["tree", "{file}", "--port", "0"],
    ["check", "{file}"],
]


@pytest.mark.parametrize("argv", NOT_A_RECORDING, ids=lambda a: " ".join(a[:2]))
def test_a_text_file_given_as_a_recording_is_refused_as_not_mcap(argv, tmp_path, capsys):
    notes = tmp_path / "notes.txt"
    notes.write_text("not a recording\n")
    code, err = _sk8o([a.format(file=notes, out=tmp_path / "fixed.mcap") for a in argv], capsys)
    assert code == 2, err
    assert "not an MCAP recording" in _one_line(err)
    assert not (tmp_path / "fixed.mcap").exists()  # nothing "recovered" from a text file


@pytest.mark.parametrize("argv", NOT_A_RECORDING, ids=lambda a: " ".join(a[:2]))
def test_a_directory_given_as_a_recording_is_refused_in_one_line(argv, tmp_path, capsys):
    folder = tmp_path / "runs"
    folder.mkdir()
    code, err = _sk8o([a.format(file=folder, out=tmp_path / "fixed.mcap") for a in argv], capsys)
    assert code == 2, err
    assert str(folder) in _one_line(err)


# --- ports, endpoints and numbers ------------------------------------------------------------------

def test_view_on_port_99999_says_the_port_range_without_a_traceback():
    r = _sk8o_process("view", "--port", "99999")
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "OverflowError" not in r.stderr
    assert r.stderr.splitlines() == [
        "sk8o view: error: argument --port: port must be 0..65535, got 99999 (see 'sk8o view --help')"]


BAD_VALUES = [
    (["view", "--port", "99999"], "port must be 0..65535"),
    (["view", "--tree-port", "-1"], "port must be 0..65535"),
    (["view", "--port", "http"], "port must be a whole number"),
    (["topics", "--connect", "tcp/127.0.0.1:70000"], "port must be 0..65535"),
    (["router", "--listen", "tcp/127.0.0.1:99999"], "port must be 0..65535"),
    (["topics", "--connect", "127.0.0.1:7447"], "endpoint must look like tcp/127.0.0.1:7447"),
    (["bridge", "--lcm-url", "udpm://239.255.76.67:99999?ttl=0"], "port must be 0..65535"),
    (["sim", MISSION, "--max-time", "inf"], "finite number of seconds > 0"),
    (["sim", MISSION, "--max-time", "ten"], "finite number of seconds > 0"),
    (["sim", MISSION, "--record-camera-every", "-1"], "whole number >= 0"),
    (["record", "--duration", "-1"], "finite number of seconds > 0"),
    (["record", "--max-messages", "0"], "whole number >= 1"),
    (["record", "--metadata", "mission"], "'mission' is not KEY=VALUE"),
    (["record", "--metadata", "=x"], "'=x' is not KEY=VALUE"),
    (["replay", "run.mcap", "--start-offset", "-2"], "finite number of seconds >= 0"),
    (["echo", "slam/pose", "--timeout", "nan"], "finite number of seconds >= 0"),
    (["mission", "status", "--timeout", "-1"], "finite number of seconds > 0"),
    (["topics", "--duration", "two"], "finite number of seconds >= 0"),
    (["slam-eval", "lab:straight_5m", "--width", "0"], "whole number >= 1"),
    (["plot", "run.mcap", "--max-side", "-5"], "whole number >= 1"),
    (["plot", "run.mcap", "--video-speed", "nan"], "finite number > 0"),
    (["realsense", "--fps", "0"], "whole number >= 1"),
    (["nosuch"], "invalid choice: 'nosuch'"),
    (["sim"], "the following arguments are required: mission"),
    (["view", "--no-such-option"], "unrecognized arguments: --no-such-option"),
]


@pytest.mark.parametrize(("argv", "says"), BAD_VALUES, ids=lambda v: " ".join(v) if isinstance(v, list) else "")
def test_a_non_numeric_or_out_of_range_option_is_a_usage_error(argv, says, capsys):
    code, err = _sk8o(argv, capsys)
    assert code == 2, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and says in err, err  # one line, not argparse's usage block


# --- the bus commands on an isolated bus ------------------------------------------------------------

def test_echo_that_hears_nothing_before_its_timeout_says_so_and_exits_1(endpoint):
    r = _sk8o_process("echo", "slam/pose", "--listen", endpoint, "--no-scouting", "--timeout", "0.5")
    assert r.returncode == 1, r.stderr
    assert r.stdout == ""
    assert "nothing arrived on slam/pose" in _one_line(r.stderr)


def test_echo_connected_to_an_endpoint_nothing_listens_at_exits_2(endpoint):
    r = _sk8o_process("echo", "slam/pose", "--connect", endpoint, "--no-scouting", "--timeout", "0.5")
    assert r.returncode == 2, r.stderr
    assert f"nothing answers at {endpoint}" in _one_line(r.stderr)


def test_topics_connected_to_an_endpoint_nothing_listens_at_exits_2(endpoint):
    r = _sk8o_process("topics", "--connect", endpoint, "--no-scouting", "--duration", "0.2")
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"nothing answered at {endpoint}" in _one_line(r.stderr)
    assert "nodes alive" not in r.stdout


def test_topics_connected_to_a_listening_session_exits_0(bus, endpoint):
    r = _sk8o_process("topics", "--connect", endpoint, "--no-scouting", "--duration", "0.2")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "nodes alive" in r.stdout
    assert r.stderr == ""


def test_a_link_reaches_an_endpoint_by_any_spelling_of_its_address():
    from sk8o.busargs import unreached

    assert unreached(["tcp/127.0.0.1:7447"], ["tcp/127.0.0.1:7447"]) == []
    assert unreached(["tcp/localhost:7447"], ["tcp/127.0.0.1:7447"]) == []
    assert unreached(["tcp/[::1]:7447"], ["tcp/[::1]:7447"]) == []
    assert unreached(["tcp/127.0.0.1:7447#iface=lo"], ["tcp/127.0.0.1:7447"]) == []
    assert unreached(["tcp/127.0.0.1:7447"], ["tcp/127.0.0.1:7448", "udp/127.0.0.1:7447"]) == [
        "tcp/127.0.0.1:7447"]
    assert unreached(["tcp/127.0.0.1:7447"], []) == ["tcp/127.0.0.1:7447"]


def test_a_bus_config_file_that_is_not_yaml_is_one_line_with_its_position(tmp_path, capsys):
    cfg = tmp_path / "bus.yaml"
    cfg.write_text("bus: {mode: peer\n")
    code, err = _sk8o(["topics", "--bus-config", str(cfg)], capsys)
    assert code == 2
    assert _one_line(err).startswith(f"{cfg}:")


# --- summaries without a goal -----------------------------------------------------------------------

def test_a_lockstep_summary_without_a_goal_says_no_goal_not_nan():
    from sim.scenario import Summary
    from sk8o.commands.sim import format_summary

    s = Summary(mission="m", world="lab", result="failed", reason="no goal given", success=False,
                sim_time_s=1.0, wall_time_s=1.0, speed_x_realtime=1.0, path_length_m=0.0,
                distance_to_goal_m=math.nan, time_tracking_lost_s=0.0, time_rate_paused_s=0.0, replans=0,
                min_clearance_m=0.5, contacts=0, first_contact_s=math.nan, contact_time_s=0.0,
                contact_obstacle="", contact_xy=None, pose_source="slam", resolution="640x480")
    text = format_summary(s)
    assert "0.00 m, no goal" in text
    assert "nan" not in text.lower()


def test_a_process_summary_without_a_goal_or_a_move_has_no_nan():
    from robot.distributed import DistributedSummary
    from sk8o.commands.sim import format_distributed

    s = DistributedSummary(mission="m", world="lab", result="failed", reason="timeout", success=False,
                           time_s=5.0, path_length_m=0.0, distance_to_goal_m=math.nan, replans=0,
                           min_clearance_m=0.5, contacts=0, contact_obstacle="", safety_violations=[],
                           resolution="640x480", latency_ms={"p50": math.nan, "p99": math.nan, "max": math.nan},
                           latency_samples=0, frames_published=0, frames_skipped={}, tick_overruns=0,
                           startup_s=math.nan, first_command_s=1.5)
    text = format_distributed(s)
    assert "0.00 m, no goal" in text
    assert "first motor command 1.5 s after launch, never moved" in text
    assert "no camera frame reached the motors" in text
    assert "nan" not in text.lower()
