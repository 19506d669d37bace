"""`sk8o record`: everything on the bus into an MCAP file; `--recover` mends a file cut by a crash."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args
from sk8o.status import StatusLine


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "record",
        help="record the bus to an MCAP file (or --recover a crashed recording)",
        description="Record every sk8o/<robot>/** message, bytes unchanged, into MCAP with protobuf "
        "schemas (opens in Foxglove). Chunks are flushed every 0.5 s, so a crash loses at most that. "
        "Stop with Ctrl-C.",
    )
    p.add_argument("-o", "--output", type=Path, help="MCAP file to write (default runs/<time>.mcap)")
    p.add_argument("--topics", nargs="+", metavar="PATTERN",
                   help="only these topics (glob patterns, e.g. 'slam/*' 'cmd/*')")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="stop after S seconds")
    p.add_argument("--max-messages", type=int, default=None, metavar="N", help="stop after N messages")
    p.add_argument("--recover", type=Path, metavar="BROKEN", default=None,
                   help="rewrite a recording cut off by a crash into a valid MCAP (-o FIXED)")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.recover is not None:
        return _recover(args)
    from bus import Bus, Node
    from bus.recorder import run_recorder

    out = args.output or Path("runs") / time.strftime("%Y%m%d-%H%M%S.mcap")
    node = Node("recorder", Bus(bus_config_from_args(args)))
    line = StatusLine()
    rec = run_recorder(node, out, args.topics, status=line.update, duration_s=args.duration,
                       max_messages=args.max_messages)
    node.close()
    line.done(f"{rec.status()} -> {out}")
    return 0


def _recover(args: argparse.Namespace) -> int:
    from common.recording import RecordingError, recover

    if args.output is None:
        print("sk8o record --recover BROKEN.mcap needs -o FIXED.mcap", file=sys.stderr)
        return 2
    try:
        counts = recover(args.recover, args.output)
    except RecordingError as exc:
        print(f"sk8o record --recover: {exc}", file=sys.stderr)
        return 2
    print(f"recovered {counts['messages']} messages on {counts['channels']} channels -> {args.output}")
    return 0
