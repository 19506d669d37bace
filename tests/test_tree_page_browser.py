"""The tree page in a real headless chromium: a running mission's boxes, their colours, playback, errors."""

from __future__ import annotations

import pytest

from debug.inspect import tree_at
from debug.tree_page import LiveTreeSource, RecordingTreeSource, TreePage
from debug.tree_picture import STATUS_RGB
from tests import webdriver
from tests.executive.harness import TEST_MISSION, open_room
from tests.executive.scripted import ScriptedRobot, node
from tests.replay import conftest as replay

# The replay tests' recorded mission (one recording per module that uses it).
mission_file = replay.mission_file
mission_recording = replay.mission_recording

pytestmark = pytest.mark.skipif(webdriver.missing() is not None, reason=str(webdriver.missing()))

HEX = {status: "#%02x%02x%02x" % rgb for status, rgb in STATUS_RGB.items()}
# The outline colour of the box named arguments[0]; whether it is arguments[1].
BOX = "const r = document.querySelector(`#tree g.node[data-name=\"${arguments[0]}\"] rect`);"
STROKE = BOX + "return r ? r.getAttribute('stroke') : null"
STROKE_IS = BOX + "return !!r && r.getAttribute('stroke') === arguments[1]"
NAMES = "Array.from(document.querySelectorAll('#tree g.node')).map((g) => g.getAttribute('data-name'))"
TICK = "(Number(document.getElementById('tick').textContent) || 0)"


@pytest.fixture
def browser():
    with webdriver.Browser() as b:
        yield b


def test_page_shows_the_running_mission_and_recolours_a_node_when_it_succeeds(browser):
    robot = ScriptedRobot(TEST_MISSION, overrides=("goal={x: 0.6, y: 0.0}",))
    robot.set_grid(*open_room())
    source = LiveTreeSource()
    page = TreePage(source)
    try:
        first = robot.tick()
        source.feed(first.snapshot.SerializeToString(), robot.now_ns)
        browser.get(page.url)
        names = [n.name for n in first.snapshot.nodes]
        shown = browser.wait_for(f"const n = {NAMES}; return n.length === {len(names)} && n",
                                 what="every node's box")
        assert sorted(shown) == sorted(names)
        text = browser.run("return document.getElementById('tree').textContent")
        assert all(name in text for name in ("follow_carrot", "tracking guard", "set_goal", "goal_reached"))
        assert node(first, "follow_carrot").feedback.split(",")[0] in text
        assert browser.run(STROKE, "follow_carrot") == HEX["RUNNING"]

        result = first
        while node(result, "follow_carrot").status == "RUNNING":  # the mission runs on, tick by tick
            result = robot.tick()
            source.feed(result.snapshot.SerializeToString(), robot.now_ns)
        assert node(result, "follow_carrot").status == "SUCCESS"
        browser.wait_for(STROKE_IS, "follow_carrot", HEX["SUCCESS"], what="follow_carrot turning green")
        assert browser.run("return document.getElementById('tick').textContent") == str(result.snapshot.tick)
        assert browser.run("return document.getElementById('connection').className") == "connected"
        assert browser.run("return window.__errors") == []
    finally:
        page.close()
    browser.wait_for("return document.getElementById('connection').className === 'disconnected'",
                     what="the page saying the server is gone")
    assert browser.run("return window.__errors") == []


def test_recording_page_plays_pauses_and_seeks_with_its_slider(browser, mission_recording):
    source = RecordingTreeSource(mission_recording)
    source.play()
    page = TreePage(source)
    try:
        browser.get(page.url)
        tick = f"return {TICK}"
        first = browser.wait_for(tick, what="a first tick")
        browser.wait_for(f"return {TICK} > {first}", what="the shown tick advancing while playing")

        browser.run("document.getElementById('play').click()")
        browser.wait_for("return window.__tree.time.playing === false", what="pause taking effect")
        held, polls = browser.run(tick), browser.run("return window.__polls")
        browser.wait_for(f"return window.__polls >= {polls + 5}", what="five more polls")
        assert browser.run(tick) == held, "paused: the tick stays"

        expected = tree_at(mission_recording, 12.8).tick
        browser.run("const s = document.getElementById('slider'); s.value = 12.8;"
                    "s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change'));")
        browser.wait_for(f"return {TICK} === {expected}", what=f"tick {expected} after seeking to 12.8 s")
        info = source.time_info()
        assert info["playing"] is False and info["t_s"] == pytest.approx(12.8, abs=0.01)
        assert browser.run(STROKE, "stop_on_tracking_loss") == HEX["RUNNING"]
        assert browser.run("return document.getElementById('play').textContent") == "play"
        assert browser.run("return window.__errors") == []
    finally:
        page.close()
