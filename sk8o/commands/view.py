"""`sk8o view [FILE.mcap]`: the live bus or a recording in the Foxglove app (WebSocket server)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args, port, positive_number


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view", help="Foxglove WebSocket view of the bus or a recording",
        description="Start a Foxglove WebSocket server: with FILE, play the recording with play/pause/"
        "seek/speed from the Foxglove app; without, stream the live bus. Grid, robot pose and "
        "transforms, path/goal/carrot markers, camera images, the tree as text and every bus topic. "
        "Open the app on ws://HOST:PORT and load docs/foxglove-layout.json.")
    p.add_argument("file", type=Path, nargs="?", default=None, help="MCAP recording (default: the live bus)")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1)")
    p.add_argument("--port", type=port, default=8765, help="port 0..65535 (default 8765; 0 picks a free one)")
    p.add_argument("--rate", type=positive_number, default=1.0, help="initial playback speed of a recording")
    p.add_argument("--loop", action="store_true", help="start the recording again at its end")
    p.add_argument("--start-paused", action="store_true",
                   help="wait for the app's play button instead of playing when the first client subscribes")
    p.add_argument("--tree-port", type=port, default=8766,
                   help="port of the tree page, the behaviour tree drawn live in a browser at "
                   "http://HOST:PORT/ (default 8766; 0 picks a free one); on a recording it follows the "
                   "playback time and its play/pause/slider drive the playback")
    p.add_argument("--no-tree-page", action="store_true", help="serve the Foxglove WebSocket only")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import threading

    from bus.node import install_signal_handlers
    from common.recording import RecordingError
    from debug.view import FoxgloveView, serve_live
    from sk8o.commands._inputs import recording_problem

    problem = None if args.file is None else recording_problem(args.file)
    if problem is not None:
        print(f"sk8o view: {problem}", file=sys.stderr)
        return 2
    stop = threading.Event()
    install_signal_handlers(stop)
    try:
        view = FoxgloveView(args.file, args.host, args.port, args.rate, args.loop, not args.start_paused,
                            tree_port=None if args.no_tree_page else args.tree_port)
    except (RecordingError, ValueError, RuntimeError) as exc:
        print(f"sk8o view: {exc}", file=sys.stderr)
        return 2
    print(f"Foxglove server on ws://{args.host}:{view.port} "
          f"({'recording ' + str(args.file) if args.file else 'live bus'}); Ctrl-C to stop", flush=True)
    if view.tree_page is not None:
        print(f"tree page on {view.tree_page.url}", flush=True)
    elif view.tree_note:
        print(f"sk8o view: {view.tree_note}", file=sys.stderr, flush=True)
    try:
        if args.file is not None:
            while not stop.wait(0.5):
                pass
        else:
            from bus import Bus, Node

            node = Node("view", Bus(bus_config_from_args(args)))
            try:
                serve_live(view, node, stop)
            finally:
                node.close()
    finally:
        view.close()
    return 0
