"""The tree page: the behaviour tree drawn live in a browser, from the bus or from a recording.

A small HTTP server (stdlib, one thread per request) serves a static page (debug/static/) and a
JSON API; the page polls ``GET /api/tree`` about 12 times a second and draws the layout of
debug.tree_picture as SVG. Where the tree comes from is a *tree source*:

    source = LiveTreeSource()                  # source.feed(snapshot_bytes, log_time_ns) per message
    source = RecordingTreeSource(path)         # every executive/tree message of an MCAP, paused at its start
    source.play(); source.pause(); source.seek(t_ns); source.set_rate(2.0)
    page = TreePage(source, host="127.0.0.1", port=0)   # serving at once; page.url, page.close()

An outside player (the Foxglove view's RecordingPlayer) drives a recording source in one of two ways:

    source = RecordingTreeSource(path, scanned=player.rec)   # reuse its scan instead of reading again
    source.follow(player.current_time, control=player)       # position = player.current_time() (ns, log
                                                             # time); the page's play / pause / seek / speed
                                                             # call control.play() / pause() / seek(t_ns) /
                                                             # set_rate(rate); without control they are off
    source.set_time(t_ns)                                    # or push each position (pauses the own clock)

``source.follow(None)`` hands the position back to the source's own clock. While following, the page
shows the player as playing while its time moves. Times are recording log
times in ns; the page shows seconds since the recording's first message, like `sk8o inspect --at`.

API: ``GET /api/tree`` -> {"time": {...}, "layout": TreeLayout.to_json() or null};
``POST /api/playback`` with JSON {"command": "play"|"pause", "seek_s": float, "rate": float} (every key
optional) -> {"time": {...}}; a live source answers 409.
"""

from __future__ import annotations

import bisect
import json
import logging
import threading
import time
from dataclasses import dataclass
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path
from typing import Callable, Protocol
from urllib.parse import urlsplit

from google.protobuf.message import DecodeError

from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import RecordedMessage
from debug.inspect import NoTreeError
from debug.scan import ScannedRecording, scan
from debug.tree_picture import layout_tree

log = logging.getLogger("sk8o.tree_page")

TREE_TOPIC = "executive/tree"
FOLLOWED_STILL_S = 0.5  # a followed player whose time has not moved for this long is shown paused
STATIC_FILES = {"/": ("tree.html", "text/html"), "/tree.html": ("tree.html", "text/html"),
                "/tree.js": ("tree.js", "text/javascript"), "/tree.css": ("tree.css", "text/css")}


class PlaybackUnsupported(RuntimeError):
    """Play, pause, seek or speed asked of a source that has no playback (the live bus)."""


@dataclass(frozen=True)
class TreeFrame:
    """One snapshot and the log time it arrived (live) or was recorded at."""

    snapshot: m.TreeSnapshot
    log_time_ns: int


class TreeSource(Protocol):
    """What the page shows: the snapshot for now, the time info, and playback (recordings only)."""

    def frame(self) -> TreeFrame | None: ...

    def time_info(self) -> dict: ...

    def control(self, command: str | None = None, seek_ns: int | None = None, rate: float | None = None) -> None:
        ...


class PlaybackControl(Protocol):
    """An outside player a recording source forwards the page's controls to (RecordingPlayer fits)."""

    def play(self) -> None: ...

    def pause(self) -> None: ...

    def seek(self, t_ns: int) -> None: ...

    def set_rate(self, rate: float) -> None: ...


class LiveTreeSource:
    """The latest snapshot fed from the bus; bytes that do not parse are counted and skipped."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._latest: TreeFrame | None = None
        self._fed_at = 0.0
        self.received = 0
        self.errors = 0

    def feed(self, snapshot_bytes: bytes, log_time_ns: int) -> bool:
        """One executive/tree payload; False when it does not parse (safe to call from any thread)."""
        snap = m.TreeSnapshot()
        try:
            snap.ParseFromString(snapshot_bytes)
        except DecodeError:
            with self._lock:
                self.errors += 1
            return False
        with self._lock:
            self._latest = TreeFrame(snap, int(log_time_ns))
            self._fed_at = self._clock()
            self.received += 1
        return True

    def frame(self) -> TreeFrame | None:
        with self._lock:
            return self._latest

    def time_info(self) -> dict:
        with self._lock:
            latest = self._latest
            age_s = self._clock() - self._fed_at if latest is not None else None
            return {"kind": "live", "received": self.received, "errors": self.errors,
                    "age_s": age_s, "t_s": latest.snapshot.timestamp.ToNanoseconds() / 1e9 if latest else None}

    def control(self, command: str | None = None, seek_ns: int | None = None, rate: float | None = None) -> None:
        raise PlaybackUnsupported("the live bus has no playback: it shows the latest snapshot")


class RecordingTreeSource:
    """Every executive/tree message of a recording and a playback position over them.

    The position runs on its own clock (play / pause / seek / set_rate), is read from an outside
    player (``follow``) or is pushed from outside (``set_time``). The frame shown is the last
    snapshot at or before the position.
    """

    def __init__(self, path: str | Path, scanned: ScannedRecording | None = None, rate: float = 1.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        rec = scanned if scanned is not None else scan(path, (TREE_TOPIC,))
        self.path = Path(path)
        self.messages: list[RecordedMessage] = [r for r in rec.messages if r.topic == TREE_TOPIC]
        if not self.messages:
            seen = ", ".join(sorted(rec.topics)) or "no messages at all"
            raise NoTreeError(f"{path}: no {TREE_TOPIC} messages to show (the recording has: {seen})")
        self.times = [r.log_time_ns for r in self.messages]
        self.origin_ns = rec.start_ns  # t = 0 s of every debug tool
        self.start_ns, self.end_ns = self.times[0], max(rec.end_ns, self.times[-1])
        self._clock = clock
        self._lock = threading.Lock()
        self._position_ns = self.start_ns
        self._anchor_s = clock()
        self._playing = False
        self.rate = rate
        self._follow: Callable[[], int] | None = None
        self._control: PlaybackControl | None = None
        self._followed = (0, 0.0)  # the followed time last read and when it last moved (own clock)
        self._decoded: tuple[int, TreeFrame | None] = (-1, None)

    # --- the position -------------------------------------------------------------------------------
    def time_ns(self) -> int:
        """The playback position (log time, ns)."""
        with self._lock:
            return self._now_locked()

    def _now_locked(self) -> int:
        if self._follow is not None:
            t_ns = int(self._follow())
            if t_ns != self._followed[0]:
                self._followed = (t_ns, self._clock())
            return t_ns
        if self._playing:
            now = self._clock()
            self._position_ns += int((now - self._anchor_s) * self.rate * 1e9)
            self._anchor_s = now
            if self._position_ns >= self.end_ns:
                self._position_ns, self._playing = self.end_ns, False
        return self._position_ns

    def play(self) -> None:
        with self._lock:
            if self._now_locked() >= self.end_ns:
                self._position_ns = self.start_ns
            self._playing, self._anchor_s = True, self._clock()

    def pause(self) -> None:
        with self._lock:
            self._now_locked()
            self._playing = False

    def seek(self, t_ns: int) -> None:
        """Move to ``t_ns`` (clamped to the recording), playing on if it was playing."""
        with self._lock:
            self._position_ns = min(max(int(t_ns), self.start_ns), self.end_ns)
            self._anchor_s = self._clock()

    def set_rate(self, rate: float) -> None:
        if not rate > 0:
            raise ValueError(f"playback rate must be above 0, not {rate}")
        with self._lock:
            self._now_locked()
            self.rate = float(rate)

    def set_time(self, t_ns: int) -> None:
        """The position set from outside: shown as is, the own clock paused."""
        with self._lock:
            self._playing = False
            self._position_ns = int(t_ns)

    def follow(self, time_fn: Callable[[], int] | None, control: PlaybackControl | None = None) -> None:
        """Take the position from ``time_fn()`` (ns) and send the page's controls to ``control``."""
        with self._lock:
            if time_fn is None:
                self._position_ns = self._now_locked()
            self._follow, self._control = time_fn, control if time_fn is not None else None
            self._playing, self._anchor_s = False, self._clock()

    def control(self, command: str | None = None, seek_ns: int | None = None, rate: float | None = None) -> None:
        """The page's request; with an outside player, forwarded to it (ignored when it has none)."""
        target: PlaybackControl | RecordingTreeSource = self
        if self._follow is not None:
            if self._control is None:
                raise PlaybackUnsupported("playback is driven by another player")
            target = self._control
        if command not in (None, "play", "pause"):
            raise ValueError(f"unknown playback command {command!r} (play or pause)")
        if command == "pause":  # before the seek, so the position stays where it was put
            target.pause()
        if rate is not None:
            target.set_rate(rate)
        if seek_ns is not None:
            target.seek(seek_ns)
        if command == "play":
            target.play()

    # --- what is shown ------------------------------------------------------------------------------
    def frame(self) -> TreeFrame | None:
        index = bisect.bisect_right(self.times, self.time_ns()) - 1
        with self._lock:
            if index != self._decoded[0]:
                self._decoded = (index, self._decode(index))
            return self._decoded[1]

    def _decode(self, index: int) -> TreeFrame | None:
        for i in range(index, -1, -1):  # a garbled message shows the snapshot before it
            snap = self.messages[i].try_decode()
            if isinstance(snap, m.TreeSnapshot):
                return TreeFrame(snap, self.times[i])
        return None

    def time_info(self) -> dict:
        frame = self.frame()
        with self._lock:
            t_ns = self._now_locked()
            following = self._follow is not None
            # An outside player is taken as playing while its time moves.
            playing = self._clock() - self._followed[1] < FOLLOWED_STILL_S if following else self._playing
            return {"kind": "recording", "path": str(self.path), "playing": playing, "rate": self.rate,
                    "following": following, "controllable": not following or self._control is not None,
                    "t_s": self._rel_s(t_ns), "start_s": self._rel_s(self.start_ns), "end_s": self._rel_s(self.end_ns),
                    "frame_t_s": self._rel_s(frame.log_time_ns) if frame else None, "ticks": len(self.times)}

    def _rel_s(self, t_ns: int) -> float:
        return round((t_ns - self.origin_ns) / 1e9, 6)

    def to_ns(self, t_s: float) -> int:
        """Seconds since the recording's first message (the page's time) as a log time."""
        return self.origin_ns + int(round(t_s * 1e9))


# --- the server ---------------------------------------------------------------------------------------
class TreePage:
    """The page and its API for one source, served on (host, port) from a thread; port 0 = a free one."""

    def __init__(self, source: TreeSource, host: str = "127.0.0.1", port: int = 0) -> None:
        self.source = source
        self._layout_lock = threading.Lock()
        self._layout_cache: tuple[TreeFrame | None, dict | None] = (None, None)
        self.server = ThreadingHTTPServer((host, port), _handler_for(self))
        self.server.daemon_threads = True
        self.host = host
        self.port = int(self.server.server_address[1])
        self._thread = threading.Thread(target=self.server.serve_forever, name="tree-page", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    def tree_json(self) -> dict:
        """What ``GET /api/tree`` answers: time info and the layout of the snapshot shown now."""
        frame = self.source.frame()
        with self._layout_lock:
            cached_frame, cached = self._layout_cache
            if frame is not cached_frame:
                cached = layout_tree(frame.snapshot).to_json() if frame is not None else None
                self._layout_cache = (frame, cached)
        return {"time": self.source.time_info(), "layout": cached}

    def playback(self, request: dict) -> dict:
        """``POST /api/playback``: ValueError for a bad request, PlaybackUnsupported for a live source."""
        command = request.get("command")
        seek_s, rate = request.get("seek_s"), request.get("rate")
        if command is not None and not isinstance(command, str):
            raise ValueError("command must be a string: play or pause")
        for key, value in (("seek_s", seek_s), ("rate", rate)):
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise ValueError(f"{key} must be a number")
        seek_ns = None
        if seek_s is not None:
            if not isinstance(self.source, RecordingTreeSource):
                raise PlaybackUnsupported("the live bus has no playback: it shows the latest snapshot")
            seek_ns = self.source.to_ns(float(seek_s))
        self.source.control(command, seek_ns, float(rate) if rate is not None else None)
        return {"time": self.source.time_info()}

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()
        self._thread.join(timeout=2.0)


def static_text(name: str) -> bytes:
    """A file of the page (debug/static/, shipped as package data)."""
    return resources.files("debug").joinpath("static", name).read_bytes()


def _handler_for(page: TreePage) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, format: str, *args: object) -> None:  # noqa: A002 - the base class's name
            log.debug("%s " + format, self.address_string(), *args)

        def _send(self, status: int, body: bytes, content_type: str) -> None:
            try:
                self.send_response(status)
                self.send_header("Content-Type", content_type)
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the browser went away mid-answer

        def _json(self, status: int, doc: dict) -> None:
            self._send(status, json.dumps(doc).encode(), "application/json")

        def do_GET(self) -> None:  # noqa: N802 - http.server's name
            path = urlsplit(self.path).path
            if path == "/api/tree":
                self._json(HTTPStatus.OK, page.tree_json())
            elif path in STATIC_FILES:
                name, content_type = STATIC_FILES[path]
                self._send(HTTPStatus.OK, static_text(name), content_type + "; charset=utf-8")
            else:
                self._json(HTTPStatus.NOT_FOUND, {"error": f"no such page: {path}"})

        def do_POST(self) -> None:  # noqa: N802 - http.server's name
            if urlsplit(self.path).path != "/api/playback":
                self._json(HTTPStatus.NOT_FOUND, {"error": f"no such endpoint: {self.path}"})
                return
            try:
                length = int(self.headers.get("Content-Length") or 0)
                request = json.loads(self.rfile.read(length) or b"{}")
                if not isinstance(request, dict):
                    raise ValueError("the body must be a JSON object")
                self._json(HTTPStatus.OK, page.playback(request))
            except PlaybackUnsupported as exc:
                self._json(HTTPStatus.CONFLICT, {"error": str(exc)})
            except ValueError as exc:  # json.JSONDecodeError is one
                self._json(HTTPStatus.BAD_REQUEST, {"error": str(exc)})

    return Handler


__all__ = ["TreeSource", "LiveTreeSource", "RecordingTreeSource", "TreeFrame", "TreePage", "PlaybackControl",
           "PlaybackUnsupported", "NoTreeError"]
