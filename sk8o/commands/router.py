"""`sk8o router`: a Zenoh router (a Python session in router mode) for the robot + laptop setup."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "router", help="run a Zenoh router that robot and laptop nodes connect to as clients",
        description="Route between Zenoh clients (robot-side nodes, executive, viewer). Start it once, "
        "usually on the robot; the others use '--mode client --connect tcp/ROBOT:7447'. Stop with Ctrl-C.")
    p.add_argument("--listen", action="append", default=None, metavar="ENDPOINT",
                   help="endpoint to listen on (repeatable; default tcp/0.0.0.0:7447)")
    p.add_argument("--connect", action="append", default=[], metavar="ENDPOINT",
                   help="another router to peer with (repeatable)")
    p.add_argument("--scouting", action="store_true", help="also answer multicast scouting on the LAN")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from robot.router import DEFAULT_LISTEN, run_router

    return run_router(tuple(args.listen or DEFAULT_LISTEN), tuple(args.connect), args.scouting)
