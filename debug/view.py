"""The Foxglove view: the live bus or a recording on a Foxglove WebSocket server (foxglove-sdk).

Every bus topic goes out under its own name with its protobuf schema (the grid already is a
foxglove.Grid), next to the Foxglove channels derived from it (common/foxglove_channels.py: frame
transforms, poses, path/goal/carrot markers, camera images, the tree as text, decisions as log lines).
Those are the channels a recording holds too, so one layout (docs/foxglove-layout.json) serves a
file opened in the app and this server alike. A recording plays with play / pause / seek / speed
from the Foxglove app's playback controls. Given ``tree_port``, the view also serves the tree page
(debug/tree_page.py): the behaviour tree drawn live, following the player's time on a recording.

The server speaks foxglove-sdk's WebSocket protocol (subprotocol `foxglove.sdk.v1`); see README.md
for the app versions that connect.
"""

from __future__ import annotations

import bisect
import logging
import threading
import time
from pathlib import Path

import foxglove
from foxglove.websocket import Capability, PlaybackCommand, PlaybackControlRequest, PlaybackState, PlaybackStatus
from google.protobuf.message import Message
from mcap_protobuf.schema import build_file_descriptor_set

from bus_schemas.registry import TOPICS
from common.foxglove_channels import DERIVED_CHANNELS, FoxgloveChannels
from common.recording import RecordedMessage
from debug.inspect import NoTreeError
from debug.scan import scan
from debug.tree_page import TREE_TOPIC, LiveTreeSource, RecordingTreeSource, TreePage, TreeSource

log = logging.getLogger("sk8o.view")


class FoxgloveBridge:
    """Turns bus messages into Foxglove channel messages: each bus topic under its own name, plus
    the derived Foxglove channels (common/foxglove_channels.py) - the same names a recording has."""

    def __init__(self, context: foxglove.Context, camera_period_s: float = 0.0) -> None:
        self.context = context
        self.derive = FoxgloveChannels(camera_period_s=camera_period_s, depth_period_s=camera_period_s)
        self._channels: dict[str, foxglove.Channel] = {}
        self._schemas: dict[str, foxglove.Schema] = {}
        self.errors = 0
        self.logged: dict[str, int] = {}

    def reset(self) -> None:
        """Forget derived state (path, goal, node statuses): playback jumped in time."""
        self.derive.reset()

    def _proto_channel(self, topic: str, message_type: type[Message]) -> foxglove.Channel:
        if topic not in self._channels:
            name = message_type.DESCRIPTOR.full_name
            if name not in self._schemas:
                self._schemas[name] = foxglove.Schema(
                    name=name, encoding="protobuf",
                    data=build_file_descriptor_set(message_type).SerializeToString())
            self._channels[topic] = foxglove.Channel(topic, schema=self._schemas[name], message_encoding="protobuf",
                                                     context=self.context)
        return self._channels[topic]

    def _log(self, topic: str, message_type: type[Message], data: bytes, log_time_ns: int) -> None:
        self._proto_channel(topic, message_type).log(data, log_time=log_time_ns)
        self.logged[topic] = self.logged.get(topic, 0) + 1

    def advertise(self, topics: list[str]) -> None:
        """Declare the channels a recording will use, so clients can subscribe before playback."""
        for name in topics:
            t = TOPICS.get(name)
            if t is None:
                continue
            if name != "camera/rgbd":
                self._proto_channel(name, t.message_type)
            for topic, mt in DERIVED_CHANNELS.get(name, ()):
                self._proto_channel(topic, mt)

    def handle(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """One bus message (serialized) at ``log_time_ns``; a bad one is counted and skipped.

        Channels a recording already derived are skipped: the bridge derives its own from the
        source messages, so a seek or a live stream gives the same picture.
        """
        t = TOPICS.get(topic)
        if t is None:
            return
        if topic != "camera/rgbd":  # 1.5 MB a frame: only its Foxglove images go out
            self._log(topic, t.message_type, data, log_time_ns)
        errors_before = self.derive.errors
        for d in self.derive.derive_bytes(topic, data):
            self._log(d.topic, d.message_type, d.data, log_time_ns)
        if self.derive.errors != errors_before:
            self.errors += self.derive.errors - errors_before
            log.debug("%s: message skipped", topic)


class RecordingPlayer:
    """Plays a recording into a bridge, driven by the Foxglove app's playback controls."""

    def __init__(self, path: str | Path, bridge: FoxgloveBridge, rate: float = 1.0, loop: bool = False) -> None:
        self.rec = scan(path, ("*",))
        if not self.rec.messages:
            raise ValueError(f"{path}: the recording has no messages to play")
        self.messages: list[RecordedMessage] = self.rec.messages
        self.times = [r.log_time_ns for r in self.messages]
        self.bridge = bridge
        self.rate = rate
        self.loop = loop
        self.server: foxglove.WebSocketServer | None = None
        self._cond = threading.Condition()
        self._playing = False
        self._index = 0
        self._anchor: tuple[int, float] | None = None
        self._stopped = False
        self._did_seek = False
        self.finished = threading.Event()

    @property
    def time_range(self) -> tuple[int, int]:
        return self.times[0], self.times[-1]

    def current_time(self) -> int:
        return self.times[min(self._index, len(self.times) - 1)]

    def state(self, request_id: str | None = None) -> PlaybackState:
        if self._index >= len(self.messages):
            status = PlaybackStatus.Ended
        else:
            status = PlaybackStatus.Playing if self._playing else PlaybackStatus.Paused
        did_seek, self._did_seek = self._did_seek, False
        return PlaybackState(status=status, current_time=self.current_time(), playback_speed=self.rate,
                             did_seek=did_seek, request_id=request_id)

    def play(self) -> None:
        with self._cond:
            if self._index >= len(self.messages):
                self._index = 0
            self._playing = True
            self._anchor = None
            self._cond.notify_all()

    def pause(self) -> None:
        with self._cond:
            self._playing = False
            self._cond.notify_all()

    def seek(self, t_ns: int) -> None:
        """Continue from the first message at or after ``t_ns`` (the latest grid and path before it
        are sent again, so the scene is complete at once)."""
        with self._cond:
            self._index = bisect.bisect_left(self.times, int(t_ns))
            self._anchor = None
            self._did_seek = True
            self.bridge.reset()
            for topic in ("map/grid", "plan/path", "executive/status"):
                earlier = [r for r in self.messages[:self._index] if r.topic == topic]
                if earlier:
                    self.bridge.handle(topic, earlier[-1].data, earlier[-1].log_time_ns)
            self._cond.notify_all()

    def set_rate(self, rate: float) -> None:
        if rate > 0:
            with self._cond:
                self.rate = float(rate)
                self._anchor = None

    def on_request(self, req: PlaybackControlRequest) -> PlaybackState:
        if req.seek_time is not None:
            self.seek(req.seek_time)
        self.set_rate(req.playback_speed)
        if req.playback_command == PlaybackCommand.Play:
            self.play()
        elif req.playback_command == PlaybackCommand.Pause:
            self.pause()
        return self.state(req.request_id)

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify_all()

    def run(self) -> None:
        """Playback loop (its own thread): messages at their recorded pace times the rate."""
        last_time_sent = 0.0
        while True:
            with self._cond:
                while not self._stopped and (not self._playing or self._index >= len(self.messages)):
                    self._cond.wait(0.2)
                if self._stopped:
                    return
                r = self.messages[self._index]
                if self._anchor is None:
                    self._anchor = (r.log_time_ns, time.monotonic())
                due_s = self._anchor[1] + (r.log_time_ns - self._anchor[0]) / 1e9 / self.rate
                remaining_s = due_s - time.monotonic()
                if remaining_s > 0:
                    self._cond.wait(min(remaining_s, 0.1))
                    continue
                self._index += 1
                ended = self._index >= len(self.messages)
            self.bridge.handle(r.topic, r.data, r.log_time_ns)
            if self.server is not None and time.monotonic() - last_time_sent > 0.05:
                self.server.broadcast_time(r.log_time_ns)
                last_time_sent = time.monotonic()
            if ended:
                if self.loop:
                    self.seek(self.times[0])
                    continue
                with self._cond:
                    self._playing = False
                if self.server is not None:
                    self.server.broadcast_playback_state(self.state())
                self.finished.set()


class _Listener(foxglove.websocket.ServerListener):
    def __init__(self, player: RecordingPlayer | None, autoplay: bool) -> None:
        self.player = player
        self.autoplay = autoplay
        self.subscriptions = 0

    def on_subscribe(self, client, channel) -> None:  # noqa: ARG002
        self.subscriptions += 1
        if self.player is not None and self.autoplay:
            self.autoplay = False  # first subscriber starts playback once; after that the app decides
            self.player.play()

    def on_playback_control_request(self, playback_control_request: PlaybackControlRequest):
        if self.player is None:
            return None
        return self.player.on_request(playback_control_request)


class FoxgloveView:
    """A running Foxglove server fed by a recording (``path``) or by the caller (live bus)."""

    def __init__(self, path: str | Path | None = None, host: str = "127.0.0.1", port: int = 8765,
                 rate: float = 1.0, loop: bool = False, autoplay: bool = True, name: str = "sk8o",
                 tree_port: int | None = None) -> None:
        self.context = foxglove.Context()
        self.bridge = FoxgloveBridge(self.context)
        self.player = RecordingPlayer(path, self.bridge, rate, loop) if path is not None else None
        self.listener = _Listener(self.player, autoplay)
        if self.player is not None:
            self.bridge.advertise(sorted(self.player.rec.topics))
            self.server = foxglove.start_server(
                name=name, host=host, port=port, context=self.context, server_listener=self.listener,
                capabilities=[Capability.Time, Capability.PlaybackControl],
                playback_time_range=self.player.time_range)
            self.player.server = self.server
            self._thread: threading.Thread | None = threading.Thread(
                target=self.player.run, name="foxglove-playback", daemon=True)
            self._thread.start()
        else:
            self.bridge.advertise(list(TOPICS))
            self.server = foxglove.start_server(name=name, host=host, port=port, context=self.context,
                                                server_listener=self.listener, capabilities=[Capability.Time])
            self._thread = None
        self.live_tree: LiveTreeSource | None = None
        self.tree_page: TreePage | None = None
        self.tree_note = ""
        if tree_port is not None:
            try:
                self.tree_page = TreePage(self._tree_source(), host, tree_port)
            except NoTreeError as exc:  # a recording without a tree still plays in Foxglove
                self.tree_note = f"no tree page: {exc}"
            except OSError as exc:
                self.close()
                raise RuntimeError(f"tree page on {host}:{tree_port}: {exc.strerror or exc}") from None

    def _tree_source(self) -> TreeSource:
        """The page follows the player (its play/pause/seek drive the player), or the live bus."""
        if self.player is None:
            self.live_tree = LiveTreeSource()
            return self.live_tree
        source = RecordingTreeSource(self.player.rec.path, scanned=self.player.rec)
        source.follow(self.player.current_time, control=self.player)
        return source

    @property
    def port(self) -> int:
        return self.server.port

    def handle(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Live input: one bus message."""
        self.bridge.handle(topic, data, log_time_ns)
        if self.live_tree is not None and topic == TREE_TOPIC:
            self.live_tree.feed(data, log_time_ns)

    def close(self) -> None:
        page = getattr(self, "tree_page", None)  # None too when the page's own start failed
        if page is not None:
            page.close()
            self.tree_page = None
        if self.player is not None:
            self.player.stop()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.server.stop()


def serve_live(view: FoxgloveView, node, stop: threading.Event) -> None:
    """Feed every sk8o/<robot>/** message of ``node``'s session to the view until ``stop``."""
    from bus.bus_time import BusTime
    from bus_schemas.registry import split_key

    bus_time = BusTime(node.clock)  # a simulation's or replay's `clock`, else the wall clock

    def on_sample(sample) -> None:
        try:
            _, name = split_key(str(sample.key_expr))
            payload = sample.payload.to_bytes()
            bus_time.observe(name, payload)
            view.handle(name, payload, bus_time.now_ns())
        except Exception as exc:  # noqa: BLE001 - a Zenoh callback must never raise
            view.bridge.errors += 1
            log.debug("live sample skipped: %s", exc)

    sub = node.bus.session.declare_subscriber(f"sk8o/{node.bus.robot}/**", on_sample)
    last_time = 0.0
    try:
        while not stop.wait(0.1):
            now = time.monotonic()
            if now - last_time >= 0.5:
                view.server.broadcast_time(bus_time.now_ns())
                last_time = now
    finally:
        sub.undeclare()


__all__ = ["FoxgloveView", "FoxgloveBridge", "RecordingPlayer", "serve_live"]
