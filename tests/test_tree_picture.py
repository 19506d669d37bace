"""The tree picture: a tidy layout of a real mission's snapshot, its JSON, and the PNG drawn from it."""

from __future__ import annotations

import json
from itertools import combinations

import cv2
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bus_schemas import sk8o_msgs_pb2 as m
from debug.tree_picture import (
    HEADER_H,
    LEFT_RIGHT,
    MIN_PICTURE_W,
    STATUS_RGB,
    TOP_DOWN,
    NodeBox,
    TreeLayout,
    box_lines,
    layout_tree,
    write_png,
)
from tests.executive.harness import TEST_MISSION, open_room
from tests.executive.scripted import ScriptedRobot


def mission_snapshot() -> m.TreeSnapshot:
    """A real executive's first tick of the harness mission (12 nodes, several statuses)."""
    robot = ScriptedRobot(TEST_MISSION)
    robot.set_grid(*open_room())
    return robot.tick().snapshot


def wide_snapshot(groups: int = 5, leaves: int = 8) -> m.TreeSnapshot:
    """A 1 + groups * (1 + leaves) node tree: a root sequence of sequences of leaves."""
    snap = m.TreeSnapshot(tick=7, mission="wide", root_status="RUNNING")
    snap.nodes.add(id=1, parent_id=0, name="root", kind="sequence", status="RUNNING")
    next_id = 2
    for g in range(groups):
        group = next_id
        snap.nodes.add(id=group, parent_id=1, name=f"group {g}", kind="sequence", status="SUCCESS")
        next_id += 1
        for leaf in range(leaves):
            snap.nodes.add(id=next_id, parent_id=group, name=f"leaf {g}.{leaf}", kind="wait", status="INVALID",
                           feedback="waiting " * 12)
            next_id += 1
    return snap


def overlap(a: NodeBox, b: NodeBox) -> bool:
    return a.x < b.x + b.w and b.x < a.x + a.w and a.y < b.y + b.h and b.y < a.y + a.h


def assert_tidy(snap: m.TreeSnapshot, layout: TreeLayout) -> None:
    boxes = {b.id: b for b in layout.nodes}
    assert sorted(boxes) == sorted(n.id for n in snap.nodes), "every node has a box"
    for a, b in combinations(layout.nodes, 2):
        assert not overlap(a, b), f"{a.name} overlaps {b.name}"
    for b in layout.nodes:
        assert 0 <= b.x and b.x + b.w <= layout.width and 0 <= b.y and b.y + b.h <= layout.height
        parent = boxes.get(b.parent_id)
        if parent is None:
            continue
        if layout.orientation == TOP_DOWN:
            assert parent.y + parent.h < b.y, f"{parent.name} is above {b.name}"
        else:
            assert parent.x + parent.w < b.x, f"{parent.name} is left of {b.name}"
    along = (lambda b: b.x) if layout.orientation == TOP_DOWN else (lambda b: b.y)
    for parent_id in {n.parent_id for n in snap.nodes}:
        siblings = [boxes[n.id] for n in snap.nodes if n.parent_id == parent_id]
        assert [along(s) for s in siblings] == sorted(along(s) for s in siblings), "siblings keep tick order"
    assert {(e.parent, e.child) for e in layout.edges} == {(n.parent_id, n.id) for n in snap.nodes if n.parent_id}


def test_mission_tree_is_laid_out_top_down_without_overlaps_parents_above_children():
    snap = mission_snapshot()
    layout = layout_tree(snap)
    assert layout.orientation == TOP_DOWN
    assert_tidy(snap, layout)
    follow = layout.box("follow_carrot")
    assert follow.status == "RUNNING" and follow.lines[1].startswith("2.95 m to go")


def test_a_46_node_tree_turns_left_to_right_and_keeps_full_size_boxes():
    snap = wide_snapshot()
    layout = layout_tree(snap)
    assert layout.orientation == LEFT_RIGHT  # 40 leaves side by side would shrink to a quarter on screen
    assert_tidy(snap, layout)
    assert layout.width < 1600 and all(b.w >= 200 for b in layout.nodes)
    assert_tidy(snap, layout_tree(snap, TOP_DOWN))


@st.composite
def random_trees(draw) -> m.TreeSnapshot:
    count = draw(st.integers(1, 45))
    snap = m.TreeSnapshot()
    for i in range(1, count + 1):
        parent = draw(st.integers(0, i - 1)) if i > 1 else 0
        snap.nodes.add(id=i, parent_id=parent, name=f"n{i}", kind="k", status="SUCCESS")
    return snap


@settings(max_examples=60, deadline=None)
@given(random_trees(), st.sampled_from([TOP_DOWN, LEFT_RIGHT]))
def test_any_tree_is_tidy_in_both_orientations(snap, orientation):
    assert_tidy(snap, layout_tree(snap, orientation))


def test_layout_json_carries_what_the_page_draws():
    doc = json.loads(json.dumps(layout_tree(mission_snapshot()).to_json()))
    node = next(n for n in doc["nodes"] if n["name"] == "follow_carrot")
    assert {"id", "name", "kind", "status", "feedback", "x", "y", "w", "h", "lines"} <= set(node)
    assert doc["colours"]["FAILURE"] == "#d72626" and doc["tick"] == 1
    assert all(len(e["points"]) == 4 for e in doc["edges"])


def test_long_feedback_is_cut_to_two_lines_that_fit_the_box():
    lines = box_lines("stop on tracking loss guard", "guard", "held by stop_on_tracking_loss: " * 6, 170)
    assert len(lines) == 3 and lines[0] == "stop on tracking lo..." and lines[1].startswith("guard: held by")
    assert lines[-1].endswith("...") and all(len(line) <= 22 for line in lines)
    assert box_lines("plan", "plan", "", 170) == ["plan"]


def test_png_is_the_layout_size_and_a_failed_node_is_drawn_red(tmp_path):
    snap = mission_snapshot()
    failed = next(n for n in snap.nodes if n.name == "plan")
    failed.status, failed.feedback = "FAILURE", "no path: the goal is inside an obstacle"
    layout = layout_tree(snap)
    path = write_png(layout, tmp_path / "tree.png", t_s=1.25)
    image = cv2.imread(str(path))
    assert image.shape == (int(layout.height) + HEADER_H, int(max(layout.width, MIN_PICTURE_W)), 3)

    def pixels_like(name: str, rgb: tuple[int, int, int]) -> int:
        b = layout.box(name)
        area = image[int(b.y) + HEADER_H:int(b.y + b.h) + HEADER_H, int(b.x):int(b.x + b.w)].astype(int)
        return int((np.abs(area - np.array(rgb[::-1])).sum(axis=2) < 40).sum())

    assert pixels_like("plan", STATUS_RGB["FAILURE"]) > 200
    assert pixels_like("follow_carrot", STATUS_RGB["RUNNING"]) > 200
    assert pixels_like("set_goal", STATUS_RGB["SUCCESS"]) > 200
    assert pixels_like("goal_reached", STATUS_RGB["INVALID"]) > 200
    assert pixels_like("set_goal", STATUS_RGB["FAILURE"]) == 0


def test_png_to_a_missing_folder_says_so(tmp_path):
    layout = layout_tree(mission_snapshot())
    try:
        write_png(layout, tmp_path / "no" / "tree.png")
    except OSError as exc:
        assert "does the folder exist" in str(exc)
    else:
        raise AssertionError("writing into a missing folder must fail")
