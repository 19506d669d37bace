"""`sk8o check RECORDING...`: the safety and contact audit of recordings, with an exit status for CI."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sk8o.commands._inputs import recording_problem


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "check", help="audit recordings: safety rules and contacts (exit 1 on a violation)",
        description="Judge every cmd/motors message of each recording against the safety rules the "
        "arbiter and the executive are built to (skills/safety_rules.py): at most 0.25 m/s and 30 deg/s; "
        "no motion while tracking is not OK or on a pose older than 0.3 s, except the blind retrace "
        "(in reverse, at most 0.10 m/s, 0.5 m, on wheel odometry); zero within one control period after "
        "the mission ended. Where the simulator's truth is recorded, every contact with an obstacle is "
        "a failure. Works on recordings from 'sk8o sim', 'sk8o run' and 'sk8o record'. "
        "Exit status: 0 every recording passed; 1 a violation, a contact, or a recording with no motor "
        "commands to judge; 2 a missing or unreadable recording.")
    p.add_argument("files", type=Path, nargs="+", metavar="RECORDING", help="MCAP recordings")
    p.add_argument("--json", action="store_true", help="one JSON list of reports on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from debug.check import RecordingError, check_recording, format_report, reports_json

    for path in args.files:  # all inputs first: a typo in the third file must not cost two audits
        problem = recording_problem(path)
        if problem is not None:
            print(f"sk8o check: {problem}", file=sys.stderr)
            return 2
    reports = []
    for path in args.files:
        try:
            reports.append(check_recording(path))
        except RecordingError as exc:
            print(f"sk8o check: {exc}", file=sys.stderr)
            return 2
        if not args.json:
            print(format_report(reports[-1]), flush=True)
    if args.json:
        print(reports_json(reports))
    elif len(reports) > 1:
        passed = sum(r.passed for r in reports)
        print(f"{passed} of {len(reports)} recordings passed")
    return 0 if all(r.passed for r in reports) else 1
