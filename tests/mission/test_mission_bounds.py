"""Hostile or runaway mission files are refused quickly, with one positioned error, never built.

Each bomb here would cost minutes or gigabytes if loading were unbounded: a subtree fan-out (two calls per
level, 20 levels = a million nodes), a file far over the size limit, YAML alias expansion, nesting past
Python's recursion limit, huge scalars and lists, a list parameter copied into every expanded node, and
error floods whose messages list every name in the file.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from executive.mission import MissionError, load_mission, validate_file, validate_text
from sk8o.cli import main as sk8o_main

ROOT = Path(__file__).resolve().parents[2]
ERROR_LINE = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<column>\d+): error: (?P<message>.+)$")


def fan_out(levels: int, leaf: str = "plan", name: str = "bomb") -> str:
    """Subtree s0 calls s1 twice, s1 calls s2 twice, ...: 2**levels leaves from a few lines."""
    lines = [f"mission: {{name: {name}}}", "subtrees:"]
    for i in range(levels):
        body = f"{{{leaf}}}" if i == levels - 1 else f"{{sequence: [s{i + 1}, s{i + 1}]}}"
        lines += [f"  s{i}:", f"    tree: {body}"]
    lines.append("tree: s0")
    return "\n".join(lines) + "\n"


def billion_laughs(levels: int = 9) -> str:
    rows = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    rows += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, levels)]
    return "mission: {name: laughs}\n" + "\n".join(rows) + "\ntree: plan\n"


def shared_waypoints(points: int, levels: int) -> str:
    """One long points2 parameter given to every leaf of a subtree fan-out."""
    listing = ", ".join(f"[{i % 7}, {i % 5}]" for i in range(points))
    head = f"mission: {{name: waypoints}}\nparameters:\n  wps: {{type: points2, default: [{listing}]}}\n"
    return head + fan_out(levels, leaf="set_goal: {waypoints: $wps, index: 0}").split("\n", 1)[1]


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def text_at(path: Path, error: MissionError) -> str:
    return path.read_text(encoding="utf-8").splitlines()[error.line - 1][error.column - 1:]


# -- the expanded tree ------------------------------------------------------------------------------

def test_subtree_fan_out_bomb_is_refused_at_the_call_that_crosses_the_limit(tmp_path: Path) -> None:
    path = write(tmp_path, "bomb.yaml", fan_out(20))
    (error,) = validate_file(path)
    assert "more than 10000 nodes" in error.message
    called = re.match(r"s(\d+)\b", text_at(path, error))
    assert called, f"the error should point at a subtree call, not {text_at(path, error)!r}"
    assert f"subtree 's{called.group(1)}'" in error.message
    assert "\n" not in str(error), "one line, no expected/suggestion lines"


def test_a_tree_just_under_the_node_limit_still_loads(tmp_path: Path) -> None:
    mission = load_mission(write(tmp_path, "big.yaml", fan_out(12)))  # 8190 nodes
    assert 8000 < sum(1 for _ in mission.tree.walk()) <= 10_000


def test_one_level_more_crosses_the_node_limit(tmp_path: Path) -> None:
    (error,) = validate_file(write(tmp_path, "over.yaml", fan_out(13)))
    assert "more than 10000 nodes" in error.message


def test_many_calls_of_one_big_subtree_are_bounded_in_all(tmp_path: Path) -> None:
    """Every subtree is checked on its own: 40 small subtrees each calling a 4000-node one."""
    text = fan_out(11)
    extra = "".join(f"  u{i}:\n    tree: s0\n" for i in range(40))
    text = text.replace("subtrees:\n", "subtrees:\n" + extra, 1)
    (error,) = validate_file(write(tmp_path, "many.yaml", text))
    assert "nodes in all" in error.message


def test_a_long_chain_of_subtrees_is_refused_not_a_recursion_error(tmp_path: Path) -> None:
    chain = "".join(f"  s{i}:\n    tree: s{i + 1}\n" for i in range(400))
    path = write(tmp_path, "chain.yaml", f"mission: {{name: chain}}\nsubtrees:\n{chain}  s400:\n    tree: plan\n"
                 "tree: s0\n")
    (error,) = validate_file(path)
    assert "nests more than 100 nodes deep" in error.message
    assert re.match(r"s\d+$", text_at(path, error))


def test_a_chain_of_subtrees_within_the_depth_limit_loads(tmp_path: Path) -> None:
    chain = "".join(f"  s{i}:\n    tree: s{i + 1}\n" for i in range(98))
    mission = load_mission(write(tmp_path, "chain.yaml", f"mission: {{name: chain}}\nsubtrees:\n{chain}"
                                 "  s98:\n    tree: plan\ntree: s0\n"))
    assert sum(1 for _ in mission.tree.walk()) == 100


def test_a_list_parameter_copied_into_every_node_is_bounded(tmp_path: Path) -> None:
    path = write(tmp_path, "wps.yaml", shared_waypoints(points=1000, levels=9))
    (error,) = validate_file(path)
    assert "values" in error.message and "more than" in error.message
    assert "\n" not in str(error)


# -- the file and its YAML ------------------------------------------------------------------------------

def test_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path: Path) -> None:
    from executive.mission.limits import MAX_FILE_BYTES

    path = tmp_path / "huge.yaml"
    with path.open("wb") as handle:  # sparse: 4 GiB on paper, nothing on disk
        handle.write(b"mission: {name: huge}\ntree: plan\n# ")
        handle.truncate(4 << 30)
    (error,) = validate_file(path)
    assert (error.file, error.line, error.column) == (str(path), 1, 1)
    assert "larger than" in error.message and f"{MAX_FILE_BYTES // 1024} KiB" in error.message


def test_text_over_the_size_limit_is_refused() -> None:
    from executive.mission.limits import MAX_FILE_BYTES

    errors = validate_text("mission: {name: m}\ntree: plan\n" + "#" * MAX_FILE_BYTES, "m.yaml")
    assert len(errors) == 1 and "larger than" in errors[0].message


def test_a_file_at_the_size_limit_is_read(tmp_path: Path) -> None:
    from executive.mission.limits import MAX_FILE_BYTES

    head = "mission: {name: m}\ntree: plan\n"
    path = write(tmp_path, "edge.yaml", head + "#" * (MAX_FILE_BYTES - len(head) - 1) + "\n")
    assert path.stat().st_size == MAX_FILE_BYTES
    assert validate_file(path) == []


@pytest.mark.parametrize("kind", ["directory", "fifo", "device"])
def test_a_mission_that_is_not_a_regular_file_is_refused_without_reading(tmp_path: Path, kind: str) -> None:
    if kind == "directory":
        path = tmp_path / "folder.yaml"
        path.mkdir()
    elif kind == "fifo":
        path = tmp_path / "pipe.yaml"
        os.mkfifo(path)  # opening it for reading would block until a writer came
    else:
        path = Path("/dev/zero")  # endless: reading it all would never end
    (error,) = validate_file(path)
    assert (error.line, error.column) == (1, 1)
    assert "not a regular file" in error.message


def test_undecodable_bytes_are_positioned(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"mission: {name: m}\ntree:\n  log: {message: caf\xe9}\n")
    (error,) = validate_file(path)
    assert (error.line, error.column) == (3, 21)
    assert "UTF-8" in error.message


def test_alias_bomb_stops_while_composing_at_the_alias(tmp_path: Path) -> None:
    path = write(tmp_path, "laughs.yaml", billion_laughs())
    (error,) = validate_file(path)
    assert "more than" in error.message and "values" in error.message
    assert text_at(path, error).startswith("*a"), "the alias that crossed the limit"


def test_nesting_far_past_the_recursion_limit_is_positioned() -> None:
    errors = validate_text("mission: {name: m}\ntree: " + "[" * 100_000 + "\n", "deep.yaml")
    assert len(errors) == 1 and "nested deeper than 200 levels" in errors[0].message
    assert errors[0].line == 2 and errors[0].column > 200


def test_huge_scalar_is_refused_with_a_short_message(tmp_path: Path) -> None:
    from executive.mission.limits import MAX_SCALAR_CHARS

    path = write(tmp_path, "long.yaml", "mission:\n  name: m\n  description: " + "x" * (MAX_SCALAR_CHARS + 1)
                 + "\ntree: plan\n")
    (error,) = validate_file(path)
    assert (error.line, error.column) == (3, 16)
    assert f"longer than {MAX_SCALAR_CHARS} characters" in error.message
    assert len(str(error)) < 300


def test_huge_key_is_refused() -> None:
    """An implicit key is at most 1024 characters in YAML; an explicit one ('? key') is not."""
    errors = validate_text("mission: {name: m}\ntree:\n  ? " + "k" * 20_000 + "\n  : {}\n", "m.yaml")
    assert len(errors) == 1 and "key longer than" in errors[0].message
    assert (errors[0].line, errors[0].column) == (3, 5)


def test_huge_list_stops_at_the_value_that_crosses_the_limit() -> None:
    from executive.mission.limits import MAX_VALUES

    text = "mission: {name: m}\nparameters:\n  many: [" + "1, " * (2 * MAX_VALUES) + "1]\ntree: plan\n"
    errors = validate_text(text, "m.yaml")
    assert len(errors) == 1 and f"more than {MAX_VALUES} values" in errors[0].message
    assert errors[0].line == 3 and errors[0].column < 3 * MAX_VALUES + 50  # stopped there


def test_an_error_flood_is_cut_short_with_short_messages(tmp_path: Path) -> None:
    """300 subtree names and 300 typos: each message would list (and compare) every name."""
    from executive.mission.limits import MAX_ERRORS

    subtrees = "".join(f"  subtree_number_{i}:\n    tree: plan\n" for i in range(300))
    tree = "".join(f"    - subtree_numbr_{i}\n" for i in range(300))
    text = f"mission: {{name: flood}}\nsubtrees:\n{subtrees}tree:\n  sequence:\n{tree}"
    errors = validate_file(write(tmp_path, "flood.yaml", text))
    assert len(errors) == MAX_ERRORS + 1
    assert "too many errors" in errors[-1].message
    assert max(len(str(error)) for error in errors) < 2000


# -- every command refuses a bomb with the one-line error ---------------------------------------------

def _one_error_line(stderr: str, path: Path) -> str:
    assert "Traceback" not in stderr
    lines = [line for line in stderr.splitlines() if ERROR_LINE.match(line)]
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"{path}:")
    return lines[0]


@pytest.mark.parametrize("command,status", [("validate", 1), ("show", 2), ("run", 2), ("sim", 2)])
def test_every_command_refuses_a_bomb_with_one_error_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        command: str, status: int) -> None:
    monkeypatch.chdir(tmp_path)  # sim must not leave a recording behind
    path = write(tmp_path, "bomb.yaml", fan_out(20))
    extra = {"run": ["--config", str(tmp_path / "robot.yaml")], "sim": ["--no-record", "--quiet"]}
    assert sk8o_main([command, str(path), *extra.get(command, [])]) == status
    line = _one_error_line(capsys.readouterr().err, path)
    assert "more than 10000 nodes" in line
    assert list(tmp_path.iterdir()) == [path]


def _sk8o() -> list[str]:
    beside = Path(sys.executable).with_name("sk8o")
    found = str(beside) if beside.exists() else shutil.which("sk8o")
    return [found] if found else [sys.executable, "-m", "sk8o.cli"]


def test_the_sk8o_entry_point_refuses_a_size_bomb_in_one_line(tmp_path: Path) -> None:
    path = tmp_path / "huge.yaml"
    with path.open("wb") as handle:
        handle.truncate(1 << 30)
    done = subprocess.run([*_sk8o(), "validate", str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "larger than" in _one_error_line(done.stderr, path)


# -- time and memory, measured in a fresh process ---------------------------------------------------

_MEASURE = textwrap.dedent("""\
    import json, resource, sys, time
    from executive.mission import validate_file

    def peak_mb():
        # VmHWM is this process's own peak; ru_maxrss would also count the parent it was forked from.
        try:
            with open("/proc/self/status") as status:
                return next(int(l.split()[1]) for l in status if l.startswith("VmHWM:")) / 1024
        except (OSError, StopIteration):
            return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    results = {}
    for path in sys.argv[1:]:
        wall, cpu = time.perf_counter(), time.process_time()
        errors = validate_file(path)
        results[path] = {"wall_s": time.perf_counter() - wall, "cpu_s": time.process_time() - cpu,
                         "errors": [str(error) for error in errors]}
    print(json.dumps({"peak_mb": peak_mb(), "files": results}))
""")


def test_bombs_are_refused_within_2_s_and_200_mb(tmp_path: Path) -> None:
    size_bomb = tmp_path / "size.yaml"
    with size_bomb.open("wb") as handle:
        handle.truncate(8 << 30)
    bombs = {
        "fan-out": write(tmp_path, "fanout.yaml", fan_out(20)),
        "size": size_bomb,
        "aliases": write(tmp_path, "laughs.yaml", billion_laughs()),
        "values": write(tmp_path, "values.yaml", shared_waypoints(points=1000, levels=16)),
        "nesting": write(tmp_path, "deep.yaml", "tree: " + "[" * 200_000 + "\n"),
    }
    done = subprocess.run([sys.executable, "-c", _MEASURE, *map(str, bombs.values())], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    print(json.dumps(report, indent=1)[:3000])
    assert report["peak_mb"] < 200, f"peak RSS {report['peak_mb']:.0f} MB"
    for kind, path in bombs.items():
        result = report["files"][str(path)]
        assert len(result["errors"]) == 1, (kind, result["errors"])
        assert ERROR_LINE.match(result["errors"][0]), (kind, result["errors"])
        # CPU time, not wall time: a busy 2-core machine stretches the one but hardly the other.
        assert result["cpu_s"] < 2.0, (kind, result)
        assert result["wall_s"] < 20.0, (kind, result)


def test_the_documented_limits_are_the_enforced_ones() -> None:
    from executive.mission import limits
    from sim.world import MAX_WORLD_BYTES, MAX_WORLD_DEPTH, MAX_WORLD_VALUES

    doc = (ROOT / "docs" / "mission-language.md").read_text(encoding="utf-8")
    section = doc.split("\n## Limits\n", 1)[1].split("\n## ", 1)[0]
    table = {cells[1].strip(): cells[2].strip() for cells in
             (line.split("|") for line in section.splitlines() if line.startswith("| ") and "---" not in line)}
    assert table == {
        "bound": "limit",
        "size of a mission file": limits.kib(limits.MAX_FILE_BYTES),
        "nesting of lists and mappings": f"{limits.MAX_DEPTH} levels",
        "YAML values in the file": f"{limits.MAX_VALUES:,}",
        "length of a scalar or key": f"{limits.MAX_SCALAR_CHARS:,} characters",
        "nodes after subtree expansion": f"{limits.MAX_TREE_NODES:,}",
        "depth of the expanded tree": f"{limits.MAX_TREE_DEPTH} nodes",
        "nodes built while checking, in all": f"{limits.MAX_CHECKED_NODES:,}",
        "list and point values in the expanded tree's parameters": f"{limits.MAX_TREE_VALUES:,}",
        "errors reported for one file": f"{limits.MAX_ERRORS}",
        "world file: size, nesting, values":
            f"{limits.kib(MAX_WORLD_BYTES)}, {MAX_WORLD_DEPTH} levels, {MAX_WORLD_VALUES:,}",
    }


def test_a_refused_sim_leaves_no_empty_recording_behind(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    path = write(tmp_path, "bomb.yaml", fan_out(20))
    assert sk8o_main(["sim", str(path), "--quiet"]) == 2  # recording on (the default)
    assert "more than 10000 nodes" in capsys.readouterr().err
    assert not list((tmp_path / "runs").glob("*.mcap"))
