"""`sk8o mission pause|resume|abort|start|goal X Y|status`: operator control from any machine on the bus.

A command carries a fresh request id; the executive answers it on executive/status (command_id,
command_accepted, command_reply), and that verdict is the exit status: a script can tell "paused" from
"ignored, the mission already succeeded" without parsing text.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
import uuid

from sk8o.busargs import add_bus_arguments, bus_config_from_args, positive_seconds
from skills.goal_range import GOAL_LIMIT_M, goal_problem

ACTIONS = ("start", "pause", "resume", "abort", "goal", "status")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mission", help="pause, resume, abort a running mission or give it a new goal",
                       description="Send an operator command on executive/command and wait for the "
                       "executive's verdict on it. Exit status 0 when the executive applied the command, 1 "
                       "when it refused or ignored it (the reason on stderr) or no executive answered, 2 "
                       "for a bad command line (a goal outside the range, for instance). 'status' only "
                       "prints the current mission status.")
    p.add_argument("action", choices=ACTIONS)
    p.add_argument("coords", nargs="*", type=float, metavar="X Y",
                   help=f"for goal: map-frame x y in metres, finite, |x|, |y| <= {GOAL_LIMIT_M:g}")
    p.add_argument("--reason", default="", help="why (shown in the mission status and the recording)")
    p.add_argument("--timeout", type=positive_seconds, default=5.0, metavar="S",
                   help="how long to wait for the executive (default 5 s)")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def _usage_problem(args: argparse.Namespace) -> str:
    """What makes the command line unusable ("" when fine), found before any bus is opened."""
    if args.action == "goal":
        if len(args.coords) != 2:
            return "sk8o mission goal needs X Y in metres (map frame)"
        problem = goal_problem(*args.coords)
        if problem and "outside" not in problem:  # say the range: 'x is not finite' alone does not
            problem += f"; a goal is map-frame metres with |x|, |y| <= {GOAL_LIMIT_M:g}"
        if problem:
            return f"sk8o mission goal: {problem}"
    elif args.coords:
        return f"sk8o mission {args.action} takes no coordinates"
    return ""


def run(args: argparse.Namespace) -> int:
    from bus import Bus, Node

    problem = _usage_problem(args)
    if problem:
        print(problem, file=sys.stderr)
        return 2
    node = Node("operator", Bus(bus_config_from_args(args)), owns_bus=True)
    try:
        if args.action == "status":
            return _status(node, args.timeout)
        return _command(node, args)
    finally:
        node.close()


def _status(node, timeout_s: float) -> int:
    status: list = []
    got = threading.Event()

    def on_status(r) -> None:
        status.append(r.msg)
        got.set()

    node.subscribe("executive/status", on_status)
    if not got.wait(timeout_s):
        print("no executive/status received", file=sys.stderr)
        return 1
    print(_status_line(status[-1]))
    return 0


def _command(node, args: argparse.Namespace) -> int:
    """Send one command with a fresh request id; the executive's verdict on it is the exit status."""
    from bus.wait import wait_for_match
    from bus_schemas import sk8o_msgs_pb2 as m

    deadline = time.monotonic() + args.timeout
    request_id = uuid.uuid4().hex
    replies: list = []
    answered = threading.Event()

    def on_status(r) -> None:
        if r.msg.command_id == request_id and not answered.is_set():
            replies.append(r.msg)
            answered.set()

    node.subscribe("executive/status", on_status)  # before sending: the verdict may come at once
    pub = node.publisher("executive/command")
    if not wait_for_match(pub, args.timeout):
        print(f"no executive on the bus (robot '{node.bus.robot}') within {args.timeout:g} s", file=sys.stderr)
        return 1
    action = getattr(m.OperatorCommand, "SET_GOAL" if args.action == "goal" else args.action.upper())
    cmd = m.OperatorCommand(action=action, reason=args.reason, sender="sk8o mission", request_id=request_id)
    cmd.timestamp.FromNanoseconds(node.clock.now_ns())
    if args.action == "goal":
        cmd.goal.x, cmd.goal.y = args.coords
    pub.publish(cmd)
    if not answered.wait(max(0.0, deadline - time.monotonic())):
        print(f"sk8o mission {args.action}: no executive answered within {args.timeout:g} s", file=sys.stderr)
        return 1
    s = replies[0]
    print(s.command_reply)
    print(_status_line(s))
    if not s.command_accepted:
        print(f"sk8o mission {args.action}: {s.command_reply or 'refused'}", file=sys.stderr)
        return 1
    return 0


def _status_line(s) -> str:
    from bus_schemas import sk8o_msgs_pb2 as m

    return (f"{s.mission}: {m.MissionStatus.State.Name(s.state).lower()} ({s.reason}); tick {s.tick}, "
            f"active: {s.active_skill or '-'}")
