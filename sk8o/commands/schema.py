"""`sk8o schema`: the JSON Schema of mission files (generated from the skill registry) or of scenario files."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from executive.mission.schema import mission_schema_text

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "schema", help="write the mission (or scenario) JSON Schema",
        description="Write the JSON Schema of mission files (generated from the skill registry), so "
                    "editors can autocomplete skills and parameters; with --scenario, that of scenario "
                    "files (`sk8o test`). Without -o it prints to stdout.")
    parser.add_argument("--scenario", action="store_true", help="the scenario file schema instead")
    parser.add_argument("-o", "--output", metavar="FILE", help="write the schema to FILE")
    parser.add_argument("--check", metavar="FILE",
                        help="exit 1 if FILE differs from the generated schema (for CI)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.scenario:
        from scenarios.schema import scenario_schema_text

        text = scenario_schema_text()
    else:
        text = mission_schema_text()
    if args.check:
        try:
            current = Path(args.check).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            print(f"sk8o schema: cannot read {args.check}: {exc}", file=sys.stderr)
            return 2
        if current != text:
            flag = " --scenario" if args.scenario else ""
            print(f"{args.check} is out of date; regenerate it with: sk8o schema{flag} -o {args.check}",
                  file=sys.stderr)
            return 1
        print(f"{args.check}: up to date")
        return 0
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
        print(f"wrote {args.output}")
        return 0
    sys.stdout.write(text)
    return 0
