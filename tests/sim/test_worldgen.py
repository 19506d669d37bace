"""Generated worlds: they load, every goal is reachable with clearance, the same seed gives the same file,
the check catches a walled-off goal, and `sk8o world` writes files and refuses misuse with one line."""

from __future__ import annotations

import itertools
import math
import re
import subprocess
import sys
import textwrap

import cv2
import numpy as np
import pytest

from sim.collision import nearest_obstacle
from sim.reachability import GOAL_CLEARANCE_M, START_CLEARANCE_M, check_reachable, reachability
from sim.world import MAX_WORLD_BYTES, load_world
from sim.worldgen import KINDS, WorldGenError, generate_world, generated_world
from sim.worldgen_layout import MAX_SOLIDS
from sim.worldgen_maze import maze_passages
from sk8o.commands.world import KIND_NAMES
from tests.cli_kit import run_sk8o
from tests.conftest import REPO, python_env

SEEDS = (0, 1, 2, 3)


def _write(tmp_path, text, name="w.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


_sk8o = run_sk8o


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(("kind", "seed"), list(itertools.product(KINDS, SEEDS)))
def test_generated_world_loads_and_every_goal_is_reachable(tmp_path, kind, seed):
    text = generate_world(kind, seed)
    assert len(text.encode()) < MAX_WORLD_BYTES
    assert text.startswith(f"# Generated test world: kind {kind}, seed {seed}.")
    world = load_world(_write(tmp_path, text, f"{kind}_{seed}.yaml"))
    assert world.name == f"{kind}_{seed}"
    assert check_reachable(world) == []
    assert len(world.boxes) + len(world.cylinders) <= MAX_SOLIDS
    assert len(world.goals) >= 3
    assert list(world.goals) == [f"goal{k}" for k in range(len(world.goals))]


@pytest.mark.parametrize("kind", KINDS)
def test_goals_keep_clearance_and_are_spread_out_from_the_start(kind):
    for seed in SEEDS:
        world = generated_world(kind, seed)
        x0, y0, _ = world.start_pose
        assert nearest_obstacle(world, x0, y0, body_height_m=1.0).clearance_m >= START_CLEARANCE_M
        points = np.array(list(world.goals.values()))
        for gx, gy in points:
            assert nearest_obstacle(world, gx, gy, body_height_m=1.0).clearance_m >= GOAL_CLEARANCE_M
            assert math.hypot(gx - x0, gy - y0) >= 3.0
        pairwise = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
        assert pairwise[~np.eye(len(points), dtype=bool)].min() >= 1.5
        # The goals in the file's map-frame comment are what World.goals_map() gives.
        header = generate_world(kind, seed).split("\nname:")[0].replace("\n#  ", "")
        for name, (mx, my) in world.goals_map().items():
            assert f"{name} ({mx:.2f}, {my:.2f})" in header


def test_same_seed_gives_the_same_text_in_another_process_and_other_seeds_differ():
    code = "import sys; from sim.worldgen import generate_world; sys.stdout.write(generate_world(sys.argv[1], 5))"
    for kind in KINDS:
        other = subprocess.run([sys.executable, "-c", code, kind], env=python_env(), cwd=REPO, capture_output=True,
                               text=True, timeout=120, check=True).stdout
        assert other == generate_world(kind, 5)
        assert generate_world(kind, 6) != other


def test_office_has_rooms_doorways_thin_desk_legs_chairs_a_narrow_gap_and_an_alcove():
    for seed in SEEDS:
        world = generated_world("office", seed)
        text = generate_world("office", seed)
        assert 8.0 <= world.size_xy_m[0] <= 14.0 and 6.0 <= world.size_xy_m[1] <= 10.0
        inner = [w for w in world.walls if w.name.startswith("inner_")]
        assert len(inner) in (2, 4)  # one or two internal walls, each split by a doorway
        for a, b in zip(inner[::2], inner[1::2], strict=True):
            gap = float(np.min(np.hypot(*(a.points_xy[:, None, :] - b.points_xy[None, :, :]).transpose(2, 0, 1))))
            assert 0.9 <= gap <= 1.2
        desks = [b for b in world.boxes if re.fullmatch(r"desk\d+", b.name)]
        assert desks and all(0.69 <= d.z_min_m <= 0.73 for d in desks)
        legs = [c for c in world.cylinders if re.fullmatch(r"desk\d+_leg\d", c.name)]
        assert len(legs) == 4 * len(desks) and all(0.02 <= c.radius_m <= 0.03 for c in legs)
        assert any(b.name.endswith("_seat") for b in world.boxes)
        assert {w.name for w in world.walls} >= {"alcove_l", "alcove_r"}
        assert "Narrow gap:" in text and "Dead end:" in text


def test_warehouse_has_shelving_pillars_and_a_blocked_aisle():
    for seed in SEEDS:
        world = generated_world("warehouse", seed)
        assert 12.0 <= max(world.size_xy_m) <= 20.0
        assert sum(b.name.startswith("rack") for b in world.boxes) >= 4
        assert any(c.name.startswith("pillar") for c in world.cylinders)
        assert any(b.name == "blocking_stack" for b in world.boxes)


def test_maze_is_a_tree_with_dead_ends():
    rng = np.random.default_rng(3)
    east, north = maze_passages(rng, 5, 6)
    assert east.sum() + north.sum() == 5 * 6 - 1  # a spanning tree: every cell, one route between any two
    degree = np.zeros((5, 6), dtype=int)
    degree[:, :-1] += east
    degree[:, 1:] += east
    degree[:-1] += north
    degree[1:] += north
    assert degree.min() >= 1 and (degree == 1).sum() >= 2
    world = generated_world("maze", 3)
    assert check_reachable(world) == []
    cells = re.search(r"cells of ([0-9.]+) m", generate_world("maze", 3))
    assert cells and 1.4 <= float(cells.group(1)) <= 2.0


def test_options_change_the_world_and_bad_ones_are_refused():
    assert generate_world("maze", 1, rows=3, cols=4) != generate_world("maze", 1)
    assert len(generated_world("office", 1, goals=6).goals) == 6
    for bad, match in [(lambda: generate_world("castle", 1), "unknown kind"),
                       (lambda: generate_world("maze", -1), "seed"),
                       (lambda: generate_world("maze", 1, colour=2), "unknown option 'colour'"),
                       (lambda: generate_world("maze", 1, rows=2.5), "whole number"),
                       (lambda: generate_world("office", 1, clutter=9), "0..2"),
                       (lambda: generate_world("office", 1, doorway_min_m=1.5, doorway_max_m=1.0), "above")]:
        with pytest.raises(WorldGenError, match=match):
            bad()


def test_a_failed_layout_is_drawn_again_from_a_derived_seed(monkeypatch):
    import sim.worldgen as worldgen

    real = worldgen._pick_goals
    calls = []

    def first_fails(*args, **kwargs):
        calls.append(1)
        return None if len(calls) % 2 == 1 else real(*args, **kwargs)

    monkeypatch.setattr(worldgen, "_pick_goals", first_fails)
    text = generate_world("office", 3)
    assert "default_rng([3, 1]), layout attempt 2." in text.replace("\n#   ", " ")
    assert text == generate_world("office", 3)  # the retry is as deterministic as the first draw
    monkeypatch.undo()
    assert text != generate_world("office", 3)
    with pytest.raises(WorldGenError, match="no maze layout with 6 reachable goals"):
        generate_world("maze", 0, rows=2, cols=2, goals=6)


def test_check_flags_a_walled_off_goal_a_goal_against_a_wall_and_a_cramped_start(tmp_path):
    path = _write(tmp_path, """\
        size_m: [8, 6]
        start: {x: 1.5, y: 3.0}
        goals:
          open: [4.0, 3.0]
          penned: [6.5, 3.0]
          hugging: [4.0, 0.3]
        walls:
          - {name: outer, points: [[0, 0], [8, 0], [8, 6], [0, 6], [0, 0]]}
          - {name: pen, points: [[5.5, 2.0], [7.5, 2.0], [7.5, 4.0], [5.5, 4.0], [5.5, 2.0]], height_m: 1.0}
        """)
    problems = check_reachable(load_world(path))
    assert len(problems) == 2, problems
    assert any("goal 'penned'" in p and "not reachable" in p for p in problems)
    assert any("goal 'hugging'" in p and "from wall 'outer'" in p for p in problems)
    # A 1 m doorway in the pen (wider than twice the grown footprint) opens it.
    text = path.read_text().replace("[[5.5, 2.0], [7.5, 2.0], [7.5, 4.0], [5.5, 4.0], [5.5, 2.0]]",
                                    "[[5.5, 2.5], [5.5, 2.0], [7.5, 2.0], [7.5, 4.0], [5.5, 4.0], [5.5, 3.5]]")
    problems = check_reachable(load_world(_write(tmp_path, text, "door.yaml")))
    assert len(problems) == 1 and "hugging" in problems[0]
    cramped = _write(tmp_path, path.read_text().replace("x: 1.5, y: 3.0", "x: 0.4, y: 3.0"), "cramped.yaml")
    problems = check_reachable(load_world(cramped))
    assert any(p.startswith("start (0.40, 3.00): only 0.40 m from wall 'outer'") for p in problems)


def test_reachability_uses_the_footprint_plus_margin():
    reach = reachability(generated_world("office", 2))
    assert reach.inflation_m == pytest.approx(0.31)
    assert not (reach.reachable & reach.blocked).any()


def test_command_kinds_match_the_generator():
    assert KIND_NAMES == KINDS


def test_cli_generate_writes_a_world_and_a_picture_and_refuses_to_overwrite(tmp_path, capsys):
    out, png = tmp_path / "office.yaml", tmp_path / "office.png"
    code, stdout, err = _sk8o(["world", "generate", "--kind", "office", "--seed", "4", "-o", str(out),
                               "--picture", str(png)], capsys)
    assert code == 0, err
    assert out.read_text() == generate_world("office", 4)
    assert f"wrote {out}" in stdout and f"wrote picture {png}" in stdout
    image = cv2.imread(str(png))
    assert image is not None and image.shape[0] > 100 and image.shape[1] > 100
    code, _, err = _sk8o(["world", "generate", "--kind", "office", "--seed", "5", "-o", str(out)], capsys)
    assert code == 2 and "exists; use --force" in _one_line(err)
    assert out.read_text() == generate_world("office", 4)
    code, _, err = _sk8o(["world", "generate", "--kind", "office", "--seed", "5", "-o", str(out), "--force"], capsys)
    assert code == 0, err
    assert out.read_text() == generate_world("office", 5)


def test_cli_generate_count_writes_consecutive_seeds_into_a_folder(tmp_path, capsys):
    folder = tmp_path / "worlds"
    code, stdout, err = _sk8o(["world", "generate", "--kind", "maze", "--seed", "7", "--count", "3", "-o",
                               str(folder), "--set", "rows=3"], capsys)
    assert code == 0, err
    assert sorted(p.name for p in folder.iterdir()) == ["maze_7.yaml", "maze_8.yaml", "maze_9.yaml"]
    assert (folder / "maze_8.yaml").read_text() == generate_world("maze", 8, rows=3)
    code, stdout, err = _sk8o(["world", "check", *sorted(str(p) for p in folder.iterdir())], capsys)
    assert code == 0, err
    assert "3 of 3 worlds passed" in stdout


@pytest.mark.parametrize("argv", [
    ["--kind", "castle", "-o", "{tmp}/x.yaml"],
    ["--kind", "maze", "--count", "-2", "-o", "{tmp}/d"],
    ["--kind", "maze", "--seed", "-1", "-o", "{tmp}/x.yaml"],
    ["--kind", "maze", "-o", "{tmp}/a_file/x.yaml"],
    ["--kind", "maze", "-o", "{tmp}/x.txt"],
    ["--kind", "maze", "-o", "{tmp}/x.yaml", "--set", "rows=99"],
    ["--kind", "maze", "-o", "{tmp}/x.yaml", "--set", "rows"],
    ["--kind", "maze", "-o", "{tmp}/x.yaml", "--picture", "{tmp}/x.jpg"],
])
def test_cli_misuse_is_one_line_and_exit_2(tmp_path, capsys, argv):
    (tmp_path / "a_file").write_text("not a folder")
    code, _, err = _sk8o(["world", "generate", *(a.format(tmp=tmp_path) for a in argv)], capsys)
    assert code == 2
    _one_line(err)
    assert not (tmp_path / "x.yaml").exists()


def test_cli_check_exit_status(tmp_path, capsys):
    code, stdout, _ = _sk8o(["world", "check", "closed_pen"], capsys)
    assert code == 1 and "goal 'inside'" in stdout and "not reachable" in stdout
    code, _, err = _sk8o(["world", "check", str(tmp_path / "missing.yaml")], capsys)
    assert code == 2 and "does not exist" in _one_line(err)
    code, _, err = _sk8o(["world"], capsys)
    assert code == 2 and "expected a subcommand" in _one_line(err)


def test_cli_in_a_real_process_unknown_kind_is_one_line():
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "world", "generate", "--kind", "castle", "-o", "x.yaml"],
                          env=python_env(), cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "unknown kind 'castle'" in _one_line(proc.stderr)
    assert proc.stdout == ""
