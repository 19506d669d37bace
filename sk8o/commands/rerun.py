"""`sk8o rerun FILE.mcap [--mission M] [--set k=v]`: re-execute the executive and compare decisions."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "rerun", help="re-execute the executive on a recording and compare decisions",
        description="Tick a fresh executive on exactly the inputs each recorded tick saw, on the "
        "recorded clock, as fast as possible, and compare every tree snapshot (statuses, feedback, "
        "command, blackboard changes) with the recorded one. Prints 'identical' or the first "
        "divergent tick side by side and the result the changed mission would have reached on the "
        "same inputs. Exit status 0 identical, 1 diverged, 2 error.")
    p.add_argument("file", type=Path, help="MCAP recording")
    p.add_argument("--mission", default=None, metavar="M",
                   help="mission file to run instead of the one the recording names")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a mission parameter (repeatable), e.g. --set max_speed_mps=0.15")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from common.recording import RecordingError
    from debug.rerun import format_report, rerun_recording
    from executive.mission import MissionErrors
    from sk8o.commands._inputs import recording_problem

    problem = recording_problem(args.file)
    if problem is not None:
        print(f"sk8o rerun: {problem}", file=sys.stderr)
        return 2
    try:
        report = rerun_recording(args.file, args.mission, args.overrides)
    except MissionErrors as exc:
        print(f"sk8o rerun: {exc}", file=sys.stderr)
        return 2
    except RecordingError as exc:
        print(f"sk8o rerun: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(report.to_json(), indent=1) if args.json else format_report(report))
    return 0 if report.identical else 1
