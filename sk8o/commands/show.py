"""`sk8o show FILE`: print a mission's tree with parameters; optionally Graphviz dot and PNG."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from executive.mission import MissionErrors, load_mission
from executive.show import GraphvizFailed, GraphvizMissing, render_tree, to_dot, write_png

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "show", help="print a mission's tree",
        description="Validate a mission and print its tree (unicode, with every parameter's final value).")
    parser.add_argument("file", metavar="FILE", help="mission YAML file")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                        help="override a mission parameter, e.g. --set goal.x=4.0 (repeatable)")
    parser.add_argument("--lines", action="store_true", help="show each node's line in the file")
    parser.add_argument("--dot", metavar="OUT.dot", help="also write the tree as Graphviz dot")
    parser.add_argument("--png", metavar="OUT.png", help="also draw the tree as PNG (needs Graphviz 'dot')")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """0 on success; 2 when the mission cannot be shown (it has errors) or the PNG cannot be drawn."""
    try:
        mission = load_mission(args.file, args.overrides)
    except MissionErrors as errors:
        # One error (a missing or unreadable file, say) is one line; several end with their count.
        print(errors.errors[0] if len(errors.errors) == 1 else errors, file=sys.stderr)
        return 2
    sys.stdout.write(render_tree(mission, show_lines=args.lines))
    dot_text = to_dot(mission)
    if args.dot:
        Path(args.dot).write_text(dot_text, encoding="utf-8")
        print(f"wrote {args.dot}")
    if args.png:
        try:
            write_png(dot_text, args.png)
        except (GraphvizMissing, GraphvizFailed) as exc:
            print(f"sk8o show: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {args.png}")
    return 0
