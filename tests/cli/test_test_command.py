"""`sk8o test` misuse and bad input: one line (or the files' positioned errors) and exit 2, never a traceback."""

from __future__ import annotations

import pytest

from tests.cli_kit import run_sk8o
from tests.conftest import REPO

MISSION = (REPO / "missions" / "reach_goal.yaml").as_posix()


_sk8o = run_sk8o


@pytest.mark.parametrize("args, says", [
    (["test", "{tmp}/nowhere"], "no such file or folder: {tmp}/nowhere"),
    (["test", "{tmp}/empty"], "no scenario files in {tmp}/empty"),
    (["test", "{tmp}/ok.yaml", "-j", "0"], "argument -j/--jobs"),
    (["test", "{tmp}/ok.yaml", "--resolution", "100x100"], "must be 4:3"),
    (["test", "{tmp}/ok.yaml", "--rerun-failed", "--out", "{tmp}/fresh"], "nothing to rerun"),
    (["test", "{tmp}/ok.yaml", "-k", "nomatch"], "-k nomatch matches none"),
])
def test_misuse_is_one_line_and_exit_2(tmp_path, capsys, args, says):
    (tmp_path / "empty").mkdir()
    (tmp_path / "ok.yaml").write_text(f"scenario: {{name: ok}}\nmission: {MISSION}\n", encoding="utf-8")
    code, _, err = _sk8o([a.format(tmp=tmp_path) for a in args], capsys)
    assert code == 2, err
    assert "Traceback" not in err
    assert says.format(tmp=tmp_path) in err
    assert len(err.strip().splitlines()) == 1, err


def test_files_with_errors_are_all_listed_with_positions_and_nothing_runs(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text(f"scenario: {{name: a}}\nmission: {MISSION}\nworld: labb\n", encoding="utf-8")
    (tmp_path / "b.yaml").write_text(f"scenario: {{name: b}}\nmission: {MISSION}\nexpect: {{resullt: failed}}\n",
                                     encoding="utf-8")
    code, _, err = _sk8o(["test", str(tmp_path), "--out", str(tmp_path / "out")], capsys)
    assert code == 2
    assert f"{tmp_path / 'a.yaml'}:3:1: error: world: the world does not load" in err
    assert f"{tmp_path / 'b.yaml'}:3:10: error: expect: unknown key 'resullt'" in err
    assert err.strip().endswith("sk8o test: 2 error(s) in the scenario files")
    assert not (tmp_path / "out").exists(), "nothing ran"


def test_list_shows_the_expanded_runs(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(f"scenario: {{name: s}}\nmission: {MISSION}\nvary: {{seed: {{count: 3}}}}\n",
                                     encoding="utf-8")
    code, out, _ = _sk8o(["test", str(tmp_path), "--list"], capsys)
    assert code == 0
    assert [line.split()[0] for line in out.splitlines()[:3]] == ["s[seed=0]", "s[seed=1]", "s[seed=2]"]
    assert "3 run(s) from 1 file(s)" in out


def test_validate_checks_scenario_files_as_sk8o_test_loads_them(tmp_path, capsys):
    code, out, _ = _sk8o(["validate", str(REPO / "missions" / "scenarios")], capsys)
    assert code == 0 and out.count(": ok") == len(list((REPO / "missions" / "scenarios").glob("*.yaml")))
    (tmp_path / "s.yaml").write_text(f"scenario: {{name: s}}\nmission: {MISSION}\nworld: labb\n", encoding="utf-8")
    code, _, err = _sk8o(["validate", str(tmp_path / "s.yaml")], capsys)
    assert code == 1 and f"{tmp_path / 's.yaml'}:3:1: error: world: the world does not load" in err


def test_sim_on_a_scenario_file_points_at_sk8o_test(capsys):
    path = REPO / "missions" / "scenarios" / "thesis_lab.yaml"
    code, _, err = _sk8o(["sim", str(path), "--no-record"], capsys)
    assert code == 2 and err.strip() == f"sk8o sim: {path} is a scenario file, not a mission: run it with " \
                                        f"'sk8o test {path}'"


@pytest.mark.parametrize("option", ["--out", "--report", "--junit"])
def test_an_output_that_cannot_be_written_is_refused_before_anything_runs(tmp_path, capsys, option):
    (tmp_path / "ok.yaml").write_text(f"scenario: {{name: ok}}\nmission: {MISSION}\n", encoding="utf-8")
    (tmp_path / "afile").write_text("", encoding="utf-8")
    blocked = tmp_path / "afile" / "x"
    target = blocked / "j.xml" if option == "--junit" else blocked
    out = [] if option == "--out" else ["--out", str(tmp_path / "out")]
    code, _, err = _sk8o(["test", str(tmp_path / "ok.yaml"), *out, option, str(target)], capsys)
    assert code == 2 and "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith(f"sk8o test: {option} {blocked}: cannot make the folder")
    assert not list(tmp_path.rglob("*.mcap")), "nothing ran"
