"""sk8o view: a Foxglove protocol client receives the grid, the pose and the tree status."""

from __future__ import annotations

import json
import threading
from pathlib import Path

from foxglove_client import collect  # noqa: E402 - tests/replay is on sys.path (rootdir conftest)
from foxglove_schemas_protobuf.Grid_pb2 import Grid
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame

from bus_schemas import sk8o_msgs_pb2 as m
from common.foxglove_channels import POSE_TOPIC, TREE_TEXT_TOPIC
from debug.view import FoxgloveView, serve_live


def test_view_of_a_recording_advertises_and_streams_grid_pose_and_tree(mission_recording):
    view = FoxgloveView(mission_recording, port=0, rate=20.0)
    try:
        channels, got = collect(f"ws://127.0.0.1:{view.port}", ["map/grid", POSE_TOPIC, TREE_TEXT_TOPIC])
        errors = view.bridge.errors
    finally:
        view.close()
    assert errors == 0, "every recorded message converts"
    assert channels["map/grid"]["schemaName"] == "foxglove.Grid"
    assert channels[POSE_TOPIC]["schemaName"] == "foxglove.PoseInFrame"
    assert {"camera/colour", "camera/depth", "camera/calibration", "plan/markers", "tf",
            "executive/log"} <= set(channels)
    grid = Grid.FromString(got["map/grid"][0])
    assert grid.column_count == 200 and grid.cell_size.x == 0.1
    pose = PoseInFrame.FromString(got[POSE_TOPIC][0])
    assert pose.frame_id == "map" and pose.pose.orientation.w != 0.0
    tree = m.TreeText.FromString(got[TREE_TEXT_TOPIC][0])
    assert tree.lines[0].startswith("[RUNNING] reach goal") and "command" in tree.text


def test_view_of_the_live_bus_streams_what_is_published(bus_pair):
    from bus.node import Node
    from bus.wait import wait_for_match
    listener, talker = bus_pair
    view_node = Node("view", listener)
    view = FoxgloveView(None, port=0)
    stop = threading.Event()
    feeder = threading.Thread(target=serve_live, args=(view, view_node, stop), daemon=True)
    feeder.start()
    pub_node = Node("perception", talker)
    pub = pub_node.publisher("slam/pose")
    assert wait_for_match(pub)
    pose = m.SlamPose(frame_id="map")
    pose.robot.x_m, pose.robot.y_m = 1.5, -0.5
    result: dict = {}

    def client() -> None:
        result["value"] = collect(f"ws://127.0.0.1:{view.port}", [POSE_TOPIC], timeout_s=20.0)

    th = threading.Thread(target=client)
    th.start()
    while th.is_alive():  # the client may subscribe at any moment: publish until it has a message
        pub.publish(pose)
        th.join(0.05)
    stop.set()
    feeder.join(2.0)
    view.close()
    pub_node.close()
    view_node.close()
    _, got = result["value"]
    received = PoseInFrame.FromString(got[POSE_TOPIC][0])
    assert (received.pose.position.x, received.pose.position.y) == (1.5, -0.5)


def test_sk8o_view_command_serves_a_recording_to_a_foxglove_client(mission_recording):
    import re
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "sk8o.cli", "view", str(mission_recording), "--port", "0",
                             "--rate", "20"], stdout=subprocess.PIPE, text=True,
                            cwd=Path(__file__).resolve().parents[2])  # `debug` imports from the repo root
    try:
        line = proc.stdout.readline()
        port = int(re.search(r"ws://127\.0\.0\.1:(\d+)", line).group(1))
        channels, got = collect(f"ws://127.0.0.1:{port}", ["map/grid", POSE_TOPIC, TREE_TEXT_TOPIC])
    finally:
        proc.terminate()
        proc.wait(10)
    assert proc.returncode == 0
    assert all(got.values()) and channels["map/grid"]["encoding"] == "protobuf"


class Handled:
    """A bridge stand-in that records what the player hands it."""

    def __init__(self) -> None:
        self.items: list[tuple[str, int]] = []
        self.cond = threading.Condition()

    def handle(self, topic: str, data: bytes, log_time_ns: int) -> None:
        with self.cond:
            self.items.append((topic, log_time_ns))
            self.cond.notify_all()

    def reset(self) -> None:
        pass

    def wait_for(self, predicate, timeout_s: float = 10.0) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: predicate(self.items), timeout_s)


def test_player_plays_pauses_and_seeks_on_recorded_time(mission_recording):
    from debug.view import RecordingPlayer

    handled = Handled()
    player = RecordingPlayer(mission_recording, handled, rate=50.0)
    runner = threading.Thread(target=player.run, daemon=True)
    runner.start()
    try:
        assert not handled.wait_for(lambda items: items, timeout_s=0.2)  # nothing before play
        player.play()
        assert handled.wait_for(lambda items: len(items) > 20)
        player.pause()
        start, _ = player.time_range
        target = start + 20_000_000_000
        with handled.cond:
            handled.items.clear()
        player.seek(target)
        # The scene is restored at once (latest grid, path and status before the target) ...
        assert {topic for topic, _ in handled.items} == {"map/grid", "plan/path", "executive/status"}
        restored = len(handled.items)
        player.play()
        assert handled.wait_for(lambda items: len(items) > restored + 5)
        # ... then playback goes on from the target.
        assert all(t >= target for _, t in handled.items[restored:])
        assert player.state().current_time >= target
    finally:
        player.stop()
        runner.join(5.0)


def test_the_carrot_marker_is_the_one_the_follower_steered_at(mission_recording):
    """Not a recomputation on a fixed look-ahead: the blackboard `carrot` of the tick, while it drives."""
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    from common.foxglove_channels import MARKERS_TOPIC
    from debug.scan import scan

    def carrots_in(got) -> set:
        return {(round(s.pose.position.x, 3), round(s.pose.position.y, 3))
                for data in got[MARKERS_TOPIC] for e in SceneUpdate.FromString(data).entities
                if e.id == "carrot" for s in e.spheres}

    view = FoxgloveView(mission_recording, port=0, rate=50.0)
    try:
        _, got = collect(f"ws://127.0.0.1:{view.port}", [MARKERS_TOPIC], timeout_s=60.0,
                         enough=lambda got: len(carrots_in(got)) >= 3)
    finally:
        view.close()
    carrots = carrots_in(got)
    written = {tuple(json.loads(c.value)) for r in scan(mission_recording, ("executive/tree",)).messages
               for c in r.decode().blackboard_changes if c.key == "carrot"}
    assert carrots, "no carrot was shown"
    assert carrots <= {(round(x, 3), round(y, 3)) for x, y in written}


def test_the_view_speaks_foxglove_sdk_v1_and_refuses_clients_that_offer_only_the_older_subprotocol():
    """What README.md promises about client versions: `foxglove.sdk.v1` connects, an old
    `foxglove.websocket.v1`-only client gets HTTP 400."""
    import asyncio

    import websockets

    async def handshake(subprotocols: list[str]) -> str:
        try:
            async with websockets.connect(f"ws://127.0.0.1:{view.port}", subprotocols=subprotocols) as ws:
                return str(ws.subprotocol)
        except websockets.exceptions.InvalidStatus as exc:
            return f"HTTP {exc.response.status_code}"

    view = FoxgloveView(None, port=0)
    try:
        assert asyncio.run(handshake(["foxglove.sdk.v1"])) == "foxglove.sdk.v1"
        assert asyncio.run(handshake(["foxglove.websocket.v1"])) == "HTTP 400"
    finally:
        view.close()


def test_the_views_tree_page_follows_the_player_and_its_controls_drive_it(mission_recording):
    """`sk8o view FILE` serves the tree page too: a seek on the page moves the Foxglove player, and the
    page shows the tree at the player's time (the same tick `sk8o inspect --at` finds)."""
    import urllib.request

    from debug.inspect import tree_at

    def api(path: str, body: dict | None = None) -> dict:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(view.tree_page.url.rstrip("/") + path, data=data,
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=5.0) as resp:
            return json.loads(resp.read())

    view = FoxgloveView(mission_recording, port=0, autoplay=False, tree_port=0)
    try:
        assert view.tree_page is not None
        api("/api/playback", {"seek_s": 12.8, "command": "pause"})
        start_ns = view.player.times[0]
        assert abs((view.player.current_time() - start_ns) / 1e9 - 12.8) < 0.1, "the page's seek moved the player"
        shown = api("/api/tree")
        assert shown["time"]["following"] is True
        assert shown["layout"]["tick"] == tree_at(mission_recording, 12.8).tick
        view.player.seek(start_ns + 20 * 10**9)  # the Foxglove app seeks: the page follows
        assert abs(api("/api/tree")["time"]["t_s"] - 20.0) < 0.1
    finally:
        view.close()
