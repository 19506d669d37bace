"""`sk8o inspect FILE.mcap [--at T [--png OUT.png]] [--json]`: a recording's topics, result and decision
timeline, or its tree at one instant (as text, JSON or a picture)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "inspect", help="summarise a recording and its decision timeline",
        description="Topics with counts and rates, duration, mission and result, then every decision "
        "with its time (seconds since the recording's first message): node status changes with "
        "their feedback, mission and tracking state changes, replans with their trigger, mapping "
        "pauses, watchdog and e-stop events, and in simulated runs every contact with an obstacle. "
        "--at T prints the whole tree at that instant with the blackboard and the inputs the tick "
        "saw; --png also draws that tree to a picture (the boxes of 'sk8o tree', coloured by status). "
        "Works on recordings mended by 'sk8o record --recover'.")
    p.add_argument("file", type=Path, help="MCAP recording")
    p.add_argument("--at", type=float, default=None, metavar="T", help="show the tree at T seconds")
    p.add_argument("--png", type=Path, default=None, metavar="OUT.png",
                   help="with --at: also draw the tree at T to this PNG file")
    p.add_argument("--kinds", nargs="+", default=None, metavar="KIND",
                   help="timeline events of these kinds only: node mission tracking replan mapping watchdog estop "
                   "contact")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from common.recording import RecordingError
    from debug.inspect import format_inspection, format_tree, inspect_recording, tree_at, write_tree_png

    if args.png is not None and args.at is None:
        print("sk8o inspect: --png draws the tree at an instant: give --at T too", file=sys.stderr)
        return 2
    try:
        if args.at is not None:
            tree = tree_at(args.file, args.at)
            print(json.dumps(tree.to_json(), indent=1) if args.json else format_tree(tree))
            if args.png is not None:
                try:
                    write_tree_png(tree, args.png)
                except OSError as exc:
                    print(f"sk8o inspect: {exc}", file=sys.stderr)
                    return 2
                print(f"wrote {args.png}", file=sys.stderr if args.json else sys.stdout)
            return 0
        ins = inspect_recording(args.file)
    except RecordingError as exc:
        print(f"sk8o inspect: {exc}", file=sys.stderr)
        return 2
    if args.kinds:
        ins.events = [e for e in ins.events if e.kind in args.kinds]
    print(json.dumps(ins.to_json(), indent=1) if args.json else format_inspection(ins))
    return 0
