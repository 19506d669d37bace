"""The tree page's sources, its JSON API, `sk8o tree` and `sk8o inspect --at T --png`."""

from __future__ import annotations

import json
import subprocess
import sys
import time
import urllib.error
import urllib.request

import cv2
import pytest

from bus import Node
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import McapRecordingWriter, RecordingError
from debug.inspect import NoTreeError, tree_at
from debug.tree_page import LiveTreeSource, PlaybackUnsupported, RecordingTreeSource, TreePage
from sk8o.cli import main as sk8o
from tests.conftest import python_env
from tests.executive.harness import TEST_MISSION, open_room
from tests.executive.scripted import ScriptedRobot
from tests.replay import conftest as replay

# The replay tests' recorded mission (one recording per module that uses it).
mission_file = replay.mission_file
mission_recording = replay.mission_recording


class ManualClock:
    """Seconds that move only when the test says so (playback arithmetic without waiting)."""

    def __init__(self) -> None:
        self.s = 100.0

    def __call__(self) -> float:
        return self.s


def get_json(url: str) -> dict:
    with urllib.request.urlopen(url, timeout=5) as answer:
        return json.load(answer)


def post_json(url: str, doc: object) -> tuple[int, dict]:
    req = urllib.request.Request(url, data=json.dumps(doc).encode(), method="POST",
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=5) as answer:
            return answer.status, json.load(answer)
    except urllib.error.HTTPError as exc:
        return exc.code, json.load(exc)


def test_recording_source_shows_the_tick_of_the_seeked_time_and_pause_holds_it(mission_recording):
    clock = ManualClock()
    source = RecordingTreeSource(mission_recording, clock=clock)
    source.seek(source.to_ns(12.8))
    frame = source.frame()
    assert frame is not None and frame.snapshot.tick == tree_at(mission_recording, 12.8).tick
    source.set_rate(2.0)
    source.play()
    clock.s += 1.0
    assert source.time_info()["t_s"] == pytest.approx(14.8)
    source.pause()
    held = source.frame()
    clock.s += 5.0
    assert source.frame() is held and source.time_info()["playing"] is False


def test_playing_past_the_end_stops_at_the_last_tick(mission_recording):
    clock = ManualClock()
    source = RecordingTreeSource(mission_recording, clock=clock)
    source.play()
    clock.s += 3600.0
    info = source.time_info()
    assert info["playing"] is False and info["t_s"] == info["end_s"]
    assert source.frame().snapshot.tick == info["ticks"]


def test_a_source_following_another_player_shows_its_time_and_sends_it_the_controls(mission_recording):
    clock = ManualClock()
    player = RecordingTreeSource(mission_recording, clock=clock)  # stands in for the view's player
    page_source = RecordingTreeSource(mission_recording, clock=clock)
    page_source.follow(player.time_ns, control=player)
    page_source.control("play", seek_ns=page_source.to_ns(20.0))
    clock.s += 0.1
    assert page_source.time_info()["playing"] is True and page_source.time_info()["t_s"] == pytest.approx(20.1)
    page_source.control("pause")
    clock.s += 1.0
    assert player.time_info()["t_s"] == pytest.approx(20.1)
    info = page_source.time_info()
    assert info["following"] is True and info["playing"] is False and info["t_s"] == pytest.approx(20.1)
    page_source.follow(None)
    page_source.set_time(page_source.to_ns(5.0))
    assert page_source.time_info()["t_s"] == pytest.approx(5.0)
    page_source.follow(player.time_ns)
    with pytest.raises(PlaybackUnsupported):
        page_source.control("play")


def test_a_recording_without_tree_messages_missing_or_not_mcap_is_one_clear_error(tmp_path):
    no_tree = tmp_path / "status_only.mcap"
    writer = McapRecordingWriter(no_tree)
    writer.write("executive/status", m.MissionStatus(mission="x").SerializeToString(), 1, 1, 1)
    writer.finish()
    with pytest.raises(NoTreeError, match="no executive/tree messages to show .*executive/status"):
        RecordingTreeSource(no_tree)
    with pytest.raises(RecordingError, match="no such recording"):
        RecordingTreeSource(tmp_path / "missing.mcap")
    (tmp_path / "notes.mcap").write_text("not a recording")
    with pytest.raises(RecordingError, match="not an MCAP recording"):
        RecordingTreeSource(tmp_path / "notes.mcap")


def test_api_serves_the_page_the_layout_and_playback(mission_recording):
    page = TreePage(RecordingTreeSource(mission_recording))
    try:
        with urllib.request.urlopen(page.url, timeout=5) as answer:
            assert b'<svg id="tree"' in answer.read()
        status, doc = post_json(page.url + "api/playback", {"command": "pause", "seek_s": 12.8})
        assert status == 200 and doc["time"]["t_s"] == pytest.approx(12.8)
        tree = get_json(page.url + "api/tree")
        names = {n["name"]: n for n in tree["layout"]["nodes"]}
        assert names["stop_on_tracking_loss"]["status"] == "RUNNING"
        assert tree["layout"]["tick"] == tree_at(mission_recording, 12.8).tick
        assert post_json(page.url + "api/playback", {"command": "rewind"})[0] == 400
        assert post_json(page.url + "api/playback", {"rate": "fast"})[0] == 400
        with pytest.raises(urllib.error.HTTPError, match="404"):
            get_json(page.url + "api/nothing")
    finally:
        page.close()


def test_live_source_shows_the_latest_fed_snapshot_and_refuses_playback():
    robot = ScriptedRobot(TEST_MISSION)
    robot.set_grid(*open_room())
    source = LiveTreeSource()
    page = TreePage(source)
    try:
        assert get_json(page.url + "api/tree")["layout"] is None
        for _ in range(3):
            source.feed(robot.tick().snapshot.SerializeToString(), robot.now_ns)
        assert not source.feed(b"\xff\xff garbage", robot.now_ns)
        tree = get_json(page.url + "api/tree")
        assert tree["layout"]["tick"] == 3 and tree["time"]["received"] == 3 and tree["time"]["errors"] == 1
        assert post_json(page.url + "api/playback", {"command": "play"})[0] == 409
    finally:
        page.close()


def test_sk8o_tree_on_a_missing_or_treeless_recording_exits_2_with_one_line(tmp_path, capsys):
    assert sk8o(["tree", str(tmp_path / "missing.mcap")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("sk8o tree: ") and "no such recording" in err
    with pytest.raises(SystemExit) as usage:  # argparse's misuse: one line, status 2
        sk8o(["tree", str(tmp_path / "missing.mcap"), "--port", "70000"])
    assert usage.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "port must be 0..65535" in err


def test_sk8o_tree_serves_the_recording_at_the_printed_url(mission_recording):
    proc = subprocess.Popen([sys.executable, "-m", "sk8o.cli", "tree", str(mission_recording), "--port", "0",
                             "--start-paused"], stdout=subprocess.PIPE, text=True, env=python_env())
    try:
        line = proc.stdout.readline()
        url = line.split(" on ", 1)[1].split()[0]
        tree = get_json(url + "api/tree")
        assert tree["time"]["playing"] is False and tree["layout"]["mission"] == "reach_goal"
    finally:
        proc.terminate()
        assert proc.wait(timeout=10) == 0


def test_sk8o_tree_live_shows_snapshots_published_on_the_bus(bus, endpoint):
    robot = ScriptedRobot(TEST_MISSION)
    robot.set_grid(*open_room())
    proc = subprocess.Popen([sys.executable, "-m", "sk8o.cli", "tree", "--port", "0", "--connect", endpoint,
                             "--no-scouting"], stdout=subprocess.PIPE, text=True, env=python_env())
    node = Node("executive", bus)
    try:
        url = proc.stdout.readline().split(" on ", 1)[1].split()[0]
        deadline = time.monotonic() + 10.0
        layout = None
        while layout is None and time.monotonic() < deadline:  # publishing until the subscriber is matched
            result = robot.tick()
            node.publish("executive/tree", result.snapshot)
            layout = get_json(url + "api/tree")["layout"]
        assert layout is not None and {n["name"] for n in layout["nodes"]} >= {"follow_carrot", "rate guard"}
    finally:
        node.close()
        proc.terminate()
        assert proc.wait(timeout=10) == 0


def test_inspect_at_t_png_draws_the_tree_at_that_instant(mission_recording, tmp_path, capsys):
    out = tmp_path / "tree.png"
    assert sk8o(["inspect", str(mission_recording), "--at", "12.8", "--png", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    image = cv2.imread(str(out))
    assert image is not None and image.shape[0] > 300 and image.shape[1] > 700
    assert sk8o(["inspect", str(mission_recording), "--png", str(out)]) == 2
    assert "give --at T too" in capsys.readouterr().err
    assert sk8o(["inspect", str(mission_recording), "--at", "12.8", "--png", str(tmp_path / "x" / "t.png")]) == 2
    assert capsys.readouterr().err.startswith("sk8o inspect: ")
