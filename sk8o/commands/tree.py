"""`sk8o tree [FILE.mcap]`: the behaviour tree as a live picture in a browser (debug.tree_page)."""

from __future__ import annotations

import argparse
import sys
import threading
from pathlib import Path
from typing import TYPE_CHECKING

from sk8o.busargs import add_bus_arguments, bus_config_from_args, port, positive_number

if TYPE_CHECKING:
    from debug.tree_page import LiveTreeSource


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tree", help="the behaviour tree live in a browser (the bus or a recording)",
        description="Serve a web page that draws the mission's behaviour tree and updates it every tick: "
        "each node a box coloured by its status (green SUCCESS, red FAILURE, amber RUNNING, grey INVALID) "
        "with its feedback text. With FILE, the recording's tree with play/pause, a time slider and "
        "speed; without, the latest executive/tree snapshot of the live bus. Open the printed URL; "
        "nothing is fetched from the internet. 'sk8o inspect FILE --at T --png OUT.png' draws one "
        "tick to a file.")
    p.add_argument("file", type=Path, nargs="?", default=None, help="MCAP recording (default: the live bus)")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1)")
    p.add_argument("--port", type=port, default=8766, help="port 0..65535 (default 8766; 0 picks a free one)")
    p.add_argument("--rate", type=positive_number, default=1.0, help="initial playback speed of a recording (> 0)")
    p.add_argument("--start-paused", action="store_true", help="show a recording's first tick, paused")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bus.node import install_signal_handlers
    from common.recording import RecordingError
    from debug.tree_page import LiveTreeSource, RecordingTreeSource, TreePage, TreeSource

    stop = threading.Event()
    install_signal_handlers(stop)
    source: TreeSource
    live: LiveTreeSource | None = None
    if args.file is not None:
        try:
            recording = RecordingTreeSource(args.file, rate=args.rate)
        except RecordingError as exc:
            print(f"sk8o tree: {exc}", file=sys.stderr)
            return 2
        if not args.start_paused:
            recording.play()
        source = recording
    else:
        source = live = LiveTreeSource()
    try:
        page = TreePage(source, args.host, args.port)
    except OSError as exc:
        print(f"sk8o tree: cannot serve on {args.host}:{args.port}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    what = f"recording {args.file}" if args.file is not None else "live bus"
    print(f"tree page on {page.url} ({what}); Ctrl-C to stop", flush=True)
    try:
        if live is None:
            while not stop.wait(0.5):
                pass
        else:
            _serve_live(live, args, stop)
    finally:
        page.close()
    return 0


def _serve_live(source: LiveTreeSource, args: argparse.Namespace, stop: threading.Event) -> None:
    """Feed every executive/tree sample of the bus to ``source`` until ``stop``."""
    from bus import Bus, Node

    node = Node("tree", Bus(bus_config_from_args(args)))
    try:
        sub = node.bus.session.declare_subscriber(
            f"sk8o/{node.bus.robot}/executive/tree",
            lambda sample: source.feed(sample.payload.to_bytes(), node.clock.now_ns()))
        try:
            while not stop.wait(0.5):
                pass
        finally:
            sub.undeclare()
    finally:
        node.close()
