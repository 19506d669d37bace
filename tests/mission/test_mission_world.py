"""`sk8o validate` checks the world a mission names, and the simulator finds it the same way.

A bare name ("lab") is a shipped world; anything with a path separator or a .yaml/.yml suffix is a file,
read relative to the mission file's folder. The file must be a regular, bounded, valid world file.
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import pytest

from executive.mission import MissionError, load_mission, validate_file
from sim.world import list_worlds
from sk8o.cli import main as sk8o_main

ROOM = "size_m: [4, 4]\nstart: {x: 1, y: 1}\ngoals: {door: [3, 3]}\n"


def mission_naming(world: str, tree: str = "plan") -> str:
    return textwrap.dedent(f"""\
        mission:
          name: m
          world: {world}
        tree: {tree}
        """)


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def elsewhere(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Run from a folder that is not the mission's, so a cwd-relative lookup would miss."""
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    return cwd


def only_error(path: Path) -> MissionError:
    errors = validate_file(path)
    assert len(errors) == 1, [str(e) for e in errors]
    return errors[0]


def test_a_shipped_world_name_is_valid(tmp_path: Path) -> None:
    assert validate_file(write(tmp_path / "m.yaml", mission_naming("lab"))) == []


def test_an_unknown_world_name_lists_the_shipped_ones(tmp_path: Path) -> None:
    error = only_error(write(tmp_path / "m.yaml", mission_naming("labb")))
    assert (error.line, error.column) == (3, 10)
    assert "unknown world 'labb'" in error.message
    assert ", ".join(list_worlds()) in str(error)
    assert error.suggestion == "lab"


def test_a_relative_world_path_is_read_from_the_mission_folder(tmp_path: Path, elsewhere: Path) -> None:
    write(tmp_path / "worlds" / "room.yaml", ROOM)
    mission = write(tmp_path / "missions" / "m.yaml", mission_naming("../worlds/room.yaml"))
    assert validate_file(mission) == []
    beside = write(tmp_path / "missions" / "beside.yaml", mission_naming("room.yaml"))
    write(tmp_path / "missions" / "room.yaml", ROOM)
    assert validate_file(beside) == []


def test_a_path_without_suffix_is_a_file_not_a_name(tmp_path: Path, elsewhere: Path) -> None:
    write(tmp_path / "worlds" / "room", ROOM)
    assert validate_file(write(tmp_path / "m.yaml", mission_naming("worlds/room"))) == []


def test_an_absolute_world_path_is_used_as_it_is(tmp_path: Path, elsewhere: Path) -> None:
    room = write(tmp_path / "abs" / "room.yaml", ROOM)
    assert validate_file(write(tmp_path / "m.yaml", mission_naming(str(room)))) == []


def test_a_missing_world_file_names_where_it_was_looked_for(tmp_path: Path, elsewhere: Path) -> None:
    write(elsewhere / "room.yaml", ROOM)  # in the working folder, which must not count
    error = only_error(write(tmp_path / "missions" / "m.yaml", mission_naming("room.yaml")))
    assert (error.file, error.line, error.column) == (str(tmp_path / "missions" / "m.yaml"), 3, 10)
    assert "does not exist" in error.message
    assert str(tmp_path / "missions" / "room.yaml") in error.message


@pytest.mark.parametrize("kind", ["directory", "fifo", "device"])
def test_a_world_that_is_not_a_regular_file_is_refused_without_reading(tmp_path: Path, kind: str) -> None:
    if kind == "directory":
        (tmp_path / "room.yaml").mkdir()
        world = "room.yaml"
    elif kind == "fifo":
        os.mkfifo(tmp_path / "room.yaml")
        world = "room.yaml"
    else:
        world = "/dev/zero"
    error = only_error(write(tmp_path / "m.yaml", mission_naming(world)))
    assert (error.line, error.column) == (3, 10)
    assert "not a regular file" in error.message


def test_a_text_file_that_is_not_a_world_is_reported_briefly(tmp_path: Path) -> None:
    passwd = "\n".join(f"user{i}:x:{1000 + i}:{1000 + i}::/home/user{i}:/bin/sh" for i in range(200))
    write(tmp_path / "passwd", passwd + "\n")
    error = only_error(write(tmp_path / "m.yaml", mission_naming("./passwd")))
    assert error.file == str(tmp_path / "passwd") and (error.line, error.column) == (1, 1)
    assert "expected a mapping at the top" in error.message
    assert len(str(error)) < 300, "the file's text must not be echoed whole"


@pytest.mark.skipif(not Path("/etc/passwd").is_file(), reason="no /etc/passwd")
def test_etc_passwd_is_not_a_world(tmp_path: Path) -> None:
    error = only_error(write(tmp_path / "m.yaml", mission_naming("/etc/passwd")))
    assert error.file == "/etc/passwd" and len(str(error)) < 300


def test_a_world_over_the_size_limit_is_refused(tmp_path: Path) -> None:
    from sim.world import MAX_WORLD_BYTES

    with (tmp_path / "big.yaml").open("wb") as handle:
        handle.write(ROOM.encode())
        handle.truncate(MAX_WORLD_BYTES + 1)
    error = only_error(write(tmp_path / "m.yaml", mission_naming("big.yaml")))
    assert (error.line, error.column) == (3, 10)
    assert f"larger than {MAX_WORLD_BYTES // 1024} KiB" in error.message


def test_an_invalid_world_is_reported_where_it_is_wrong(tmp_path: Path) -> None:
    world = write(tmp_path / "bad.yaml", ROOM + "boxes:\n  - {name: b, centre: [2, 2], size: [1], height_m: 0.5}\n")
    mission = write(tmp_path / "m.yaml", mission_naming("bad.yaml"))
    error = only_error(mission)
    assert (error.file, error.line) == (str(world), 5)
    assert "boxes[0].size" in error.message and "expected a list of 2 positive numbers" in error.message
    assert f"{mission}:3" in error.message, "says which mission named the world"


def test_a_world_alias_bomb_is_refused_positioned(tmp_path: Path) -> None:
    points = ", ".join(f"[{i % 4}, {i % 3}]" for i in range(1000))
    walls = ", ".join(["*w"] * 2000)
    write(tmp_path / "bomb.yaml", f"{ROOM}wall: &w {{points: [{points}]}}\nwalls: [{walls}]\n")
    error = only_error(write(tmp_path / "m.yaml", mission_naming("bomb.yaml")))
    assert error.file == str(tmp_path / "bomb.yaml") and error.line == 5
    assert "more than" in error.message and "values" in error.message


def test_a_deeply_nested_world_is_refused_positioned(tmp_path: Path) -> None:
    write(tmp_path / "deep.yaml", ROOM + "goals: " + "[" * 50_000 + "\n")
    error = only_error(write(tmp_path / "m.yaml", mission_naming("deep.yaml")))
    assert error.file == str(tmp_path / "deep.yaml") and error.line == 4 and error.column > 7


def test_world_errors_come_with_the_mission_errors(tmp_path: Path) -> None:
    errors = validate_file(write(tmp_path / "m.yaml", mission_naming("nowhere.yaml", tree="folow_carrot")))
    messages = sorted(error.message for error in errors)
    assert len(errors) == 2
    assert any("unknown node kind" in m for m in messages) and any("does not exist" in m for m in messages)


def test_validate_prints_the_world_error_and_exits_one(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mission = write(tmp_path / "m.yaml", mission_naming("nowhere.yaml"))
    assert sk8o_main(["validate", str(mission)]) == 1
    err = capsys.readouterr().err
    assert f"{mission}:3:10: error: world 'nowhere.yaml'" in err and "Traceback" not in err


def test_validate_help_says_it_checks_the_world(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        sk8o_main(["validate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "world" in out and "relative to the mission" in out and "limits" in out


def test_the_simulator_reads_the_mission_world_from_the_mission_folder(
        tmp_path: Path, elsewhere: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The runner loads the same file validate checked (here an invalid one, so it stops at once)."""
    from executive.mission.worlds import mission_world

    world = write(tmp_path / "worlds" / "w.yaml", "size_m: [4, 4]\n")
    mission = write(tmp_path / "missions" / "m.yaml", mission_naming("../worlds/w.yaml"))
    assert Path(mission_world(load_mission(mission))).resolve() == world.resolve()
    assert sk8o_main(["sim", str(mission), "--no-record", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "missing required key 'start'" in err and "Traceback" not in err
    assert list(elsewhere.iterdir()) == []


def test_a_mission_without_a_world_needs_none(tmp_path: Path) -> None:
    from executive.mission.worlds import mission_world

    path = write(tmp_path / "m.yaml", "mission: {name: m}\ntree: plan\n")
    assert validate_file(path) == [] and mission_world(load_mission(path)) is None
    assert mission_world(load_mission(write(tmp_path / "n.yaml", mission_naming("lab")))) == "lab"
