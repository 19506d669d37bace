"""`sk8o validate`, `sk8o show` and `sk8o schema`, driven through their argparse registration."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from executive.mission import load_mission
from executive.mission.schema import mission_schema_text
from executive.show import GraphvizMissing, render_tree, to_dot, write_png
from sk8o.commands import schema as schema_cmd
from sk8o.commands import show as show_cmd
from sk8o.commands import validate as validate_cmd

ROOT = Path(__file__).resolve().parents[2]
REACH_GOAL = ROOT / "missions" / "reach_goal.yaml"
INVALID = ROOT / "tests" / "mission" / "invalid"


def _run(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="sk8o")
    sub = parser.add_subparsers(dest="command")
    for module in (validate_cmd, show_cmd, schema_cmd):
        module.register(sub)
    args = parser.parse_args(list(argv))
    return args.func(args)


def test_validate_exits_zero_for_valid_missions(capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in (ROOT / "missions").glob("*.yaml"))
    assert _run("validate", *files) == 0
    out = capsys.readouterr().out
    assert all(f"{file}: ok" in out for file in files)


def test_validate_prints_every_error_of_every_file_and_exits_one(capsys: pytest.CaptureFixture[str]) -> None:
    many, typo = INVALID / "many_errors.yaml", INVALID / "unknown_skill.yaml"
    assert _run("validate", str(REACH_GOAL), str(many), str(typo)) == 1
    err = capsys.readouterr().err
    assert err.count(f"{many}:") == 5 + 1  # five errors and the per-file count
    assert f"{typo}:8:7: error: unknown node kind 'folow_carrot'" in err
    assert "did you mean follow_carrot?" in err
    assert "2 of 3 files have errors (6 in all)" in err


def test_validate_of_a_folder_checks_every_mission_in_it(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run("validate", str(INVALID)) == 1
    count = len(list(INVALID.glob("*.yaml")))
    assert f"of {count} files have errors" in capsys.readouterr().err


def test_validate_applies_set_overrides(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run("validate", str(REACH_GOAL), "--set", "max_speed_mps=0.5") == 1
    assert "--set max_speed_mps=0.5: 0.5 m/s is above the maximum 0.25 m/s" in capsys.readouterr().err


def test_show_prints_the_tree_and_writes_dot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dot_file = tmp_path / "tree.dot"
    assert _run("show", str(REACH_GOAL), "--dot", str(dot_file), "--set", "goal=[3.25, 1.5]") == 0
    out = capsys.readouterr().out
    assert "└─ " in out and "set_goal  goal=(3.25, 1.5)" in out
    assert "condition: stop_on_tracking_loss" in out
    dot = dot_file.read_text(encoding="utf-8")
    assert dot.startswith("digraph mission {") and dot.rstrip().endswith("}")
    assert dot.count(" -> ") == sum(1 for _ in load_mission(REACH_GOAL).tree.walk()) - 1


def test_show_of_an_invalid_mission_prints_errors_and_exits_one(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run("show", str(INVALID / "empty_composite.yaml")) == 2  # cannot be shown: not done
    assert "empty composite: fallback has no children" in capsys.readouterr().err


def test_png_without_graphviz_says_what_to_do(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setattr("executive.show.shutil.which", lambda name: None)
    with pytest.raises(GraphvizMissing, match="install graphviz"):
        write_png(to_dot(load_mission(REACH_GOAL)), tmp_path / "tree.png")
    assert _run("show", str(REACH_GOAL), "--png", str(tmp_path / "tree.png")) == 2


def test_tree_lines_point_back_at_the_file() -> None:
    mission = load_mission(REACH_GOAL)
    text = render_tree(mission, show_lines=True)
    assert "follow_carrot" in text
    follow = next(n for n in mission.tree.walk() if n.kind == "follow_carrot")
    line = next(row for row in text.splitlines() if "follow_carrot" in row)
    assert line.endswith(f"[line {follow.line}]")


def test_schema_command_writes_and_checks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "mission.schema.json"
    assert _run("schema", "-o", str(out)) == 0
    assert out.read_text(encoding="utf-8") == mission_schema_text()
    assert _run("schema", "--check", str(out)) == 0
    out.write_text("{}\n", encoding="utf-8")
    assert _run("schema", "--check", str(out)) == 1
    assert "out of date" in capsys.readouterr().err
