"""`sk8o mission pause|resume|abort|start|goal X Y|status`: operator control from any machine on the bus."""

from __future__ import annotations

import argparse
import sys
import threading

from sk8o.busargs import add_bus_arguments, bus_config_from_args

ACTIONS = ("start", "pause", "resume", "abort", "goal", "status")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mission", help="pause, resume, abort a running mission or give it a new goal",
                       description="Send an operator command on executive/command and wait for the "
                       "executive's next status. 'status' only prints the current mission status.")
    p.add_argument("action", choices=ACTIONS)
    p.add_argument("coords", nargs="*", type=float, metavar="X Y", help="for goal: map-frame x y in metres")
    p.add_argument("--reason", default="", help="why (shown in the mission status and the recording)")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S",
                   help="how long to wait for the executive (default 5 s)")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bus import Bus, Node
    from bus.wait import wait_for_match
    from bus_schemas import sk8o_msgs_pb2 as m

    if args.action == "goal" and len(args.coords) != 2:
        print("sk8o mission goal needs X Y in metres (map frame)", file=sys.stderr)
        return 2
    if args.action != "goal" and args.coords:
        print(f"sk8o mission {args.action} takes no coordinates", file=sys.stderr)
        return 2
    node = Node("operator", Bus(bus_config_from_args(args)))
    node._owns_bus = True
    status: list = []
    got = threading.Event()

    def on_status(r) -> None:
        status.append(r.msg)
        got.set()

    node.subscribe("executive/status", on_status)
    try:
        if args.action != "status":
            pub = node.publisher("executive/command")
            if not wait_for_match(pub, args.timeout):
                print(f"no executive on the bus (robot '{node.bus.robot}') within {args.timeout:.0f} s",
                      file=sys.stderr)
                return 1
            action = getattr(m.OperatorCommand, "SET_GOAL" if args.action == "goal" else args.action.upper())
            cmd = m.OperatorCommand(action=action, reason=args.reason, sender="sk8o mission")
            cmd.timestamp.FromNanoseconds(node.clock.now_ns())
            if args.action == "goal":
                cmd.goal.x, cmd.goal.y = args.coords
            pub.publish(cmd)
            got.clear()
            status.clear()
        if not got.wait(args.timeout):
            print("no executive/status received", file=sys.stderr)
            return 1
        s = status[-1]
        print(f"{s.mission}: {m.MissionStatus.State.Name(s.state).lower()} ({s.reason}); tick {s.tick}, "
              f"active: {s.active_skill or '-'}")
        return 0
    finally:
        node.close()
