"""`sk8o record`: everything on the bus into an MCAP file; `--recover` mends a file cut by a crash."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args, positive_int, positive_seconds
from sk8o.status import StatusLine


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "record",
        help="record the bus to an MCAP file (or --recover a crashed recording)",
        description="Record every sk8o/<robot>/** message, bytes unchanged, into MCAP with protobuf "
        "schemas, next to the Foxglove channels derived from them (transforms, poses, markers, "
        "camera images at 5 Hz colour and 1 Hz depth, the tree as text), so the file opens in Foxglove "
        "as it is. Log times follow the "
        "bus's `clock` when a simulation or replay publishes one. Chunks are flushed every 0.5 s, so a "
        "crash loses at most that. Stop with Ctrl-C.",
    )
    p.add_argument("-o", "--output", type=Path, help="MCAP file to write (default runs/<time>.mcap)")
    p.add_argument("--topics", nargs="+", metavar="PATTERN",
                   help="only these topics (glob patterns, e.g. 'slam/*' 'cmd/*')")
    p.add_argument("--duration", type=positive_seconds, default=None, metavar="S", help="stop after S seconds")
    p.add_argument("--max-messages", type=positive_int, default=None, metavar="N", help="stop after N messages")
    p.add_argument("--raw-only", action="store_true",
                   help="record the bus messages only, without the derived Foxglove channels")
    p.add_argument("--metadata", type=_metadata_entry, action="append", default=[], metavar="KEY=VALUE",
                   help="store KEY=VALUE in the recording's 'sk8o' metadata (repeatable); `sk8o rerun` reads "
                   "mission, overrides (a JSON list of --set texts), control_period_s and planner_searches "
                   "from there. The process topologies pass them for you")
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
                       max_messages=args.max_messages, foxglove=not args.raw_only, metadata=dict(args.metadata))
    node.close()
    line.done(f"{rec.status()} -> {out}")
    return 0


def _metadata_entry(text: str) -> tuple[str, str]:
    key, equals, value = text.partition("=")
    if not equals or not key.strip():
        raise argparse.ArgumentTypeError(f"'{text}' is not KEY=VALUE")
    return key.strip(), value


def _recover(args: argparse.Namespace) -> int:
    from common.recording import RecordingError, recover
    from sk8o.commands._inputs import recording_problem

    if args.output is None:
        print("sk8o record --recover BROKEN.mcap needs -o FIXED.mcap", file=sys.stderr)
        return 2
    problem = recording_problem(args.recover)  # else a text file "recovers" into an empty recording
    if args.output.resolve() == args.recover.resolve():
        problem = "write the recovered recording to a new file, not over the broken one"
    if problem is not None:
        print(f"sk8o record --recover: {problem}", file=sys.stderr)
        return 2
    try:
        counts = recover(args.recover, args.output)
    except RecordingError as exc:
        print(f"sk8o record --recover: {exc}", file=sys.stderr)
        return 2
    print(f"recovered {counts['messages']} messages on {counts['channels']} channels -> {args.output}")
    return 0
