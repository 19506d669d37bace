"""`sk8o validate FILE...`: check mission (and scenario) files, and the worlds they name, before anything runs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from executive.mission import validate_file
from executive.mission.limits import MAX_FILE_BYTES, MAX_TREE_NODES, kib

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "validate", help="check mission files and the worlds they name",
        description="Check mission files: YAML syntax, skills and their parameters, units, ranges, "
                    "$references and subtrees, and the world each one names (a shipped world such as 'lab', "
                    "or a world file, read relative to the mission file's folder). A file past the limits "
                    f"(at most {kib(MAX_FILE_BYTES)}, {MAX_TREE_NODES} nodes after subtree expansion; see the "
                    "Limits section of docs/mission-language.md) is refused with one error. A scenario file "
                    "(top-level 'scenario:' key, docs/scenarios.md) is checked as `sk8o test` loads it. Prints "
                    "every error as file:line:column and exits 1 if any.")
    parser.add_argument("files", nargs="+", metavar="FILE", help="mission YAML files (a folder: its *.yaml)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                        help="override a mission parameter, e.g. --set goal.x=4.0 (repeatable)")
    parser.add_argument("-q", "--quiet", action="store_true", help="print errors only")
    parser.set_defaults(func=run)


def _expand(paths: list[str]) -> list[str]:
    """Files as given; a directory stands for the *.yaml files in it."""
    files: list[str] = []
    for path in paths:
        folder = Path(path)
        files += sorted(str(p) for p in folder.glob("*.yaml")) if folder.is_dir() else [path]
    return files


def _scenario_errors(file: str) -> list:
    from scenarios.loader import ScenarioErrors, load_scenario

    try:
        load_scenario(file)
    except ScenarioErrors as exc:
        return exc.errors
    return []


def run(args: argparse.Namespace) -> int:
    """Validate each file; 0 when all are valid, 1 when any has an error, 2 when a file is missing."""
    failed = 0
    total = 0
    args.files = _expand(args.files)
    missing = [f for f in args.files if not Path(f).exists()]
    if missing:
        for f in missing:
            print(f"sk8o validate: {f}: no such file", file=sys.stderr)
        return 2
    from scenarios.loader import is_scenario_file  # jsonschema: only when something is validated

    for file in args.files:
        errors = _scenario_errors(file) if is_scenario_file(Path(file)) else validate_file(file, args.overrides)
        for error in errors:
            print(error, file=sys.stderr)
        if errors:
            failed += 1
            total += len(errors)
            print(f"{file}: {len(errors)} error{'s' if len(errors) != 1 else ''}", file=sys.stderr)
        elif not args.quiet:
            print(f"{file}: ok")
    if failed and len(args.files) > 1:
        print(f"{failed} of {len(args.files)} files have errors ({total} in all)", file=sys.stderr)
    return 1 if failed else 0
