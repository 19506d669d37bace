"""`sk8o topics` (what is on the bus now, with rates) and `sk8o echo TOPIC` (decoded messages)."""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from collections import defaultdict
from typing import TYPE_CHECKING

from sk8o.busargs import (
    add_bus_arguments,
    bus_config_from_args,
    describe_bus,
    positive_int,
    seconds,
    unreached_connect_endpoints,
)

if TYPE_CHECKING:
    from bus import Node

EXIT_HELP = ("Exit status: 0 done; 1 nothing arrived within --timeout; 2 usage error, or a --connect "
             "endpoint that nothing answers at.")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("topics", help="list topics on the bus now, with rates, live nodes and their counters",
                       description="Listen for a while and list every sk8o topic seen, its type, count "
                       "and rate (and messages whose declared type is not the topic's), the nodes that "
                       "are alive (liveliness tokens), and each node's diagnostics: messages received "
                       "and dropped by reason, callback errors, overruns, clock skew and warnings. "
                       "Exit status: 0 done; 2 usage error, or a --connect endpoint that nothing answered "
                       "at within the listening time (nothing listens there).")
    p.add_argument("--duration", type=seconds, default=2.0, metavar="S", help="listen for S seconds (default 2)")
    p.add_argument("--all", action="store_true", help="also list registry topics not seen")
    add_bus_arguments(p)
    p.set_defaults(func=run_topics)

    e = sub.add_parser("echo", help="print decoded messages of a topic",
                       description="Print every message of TOPIC (e.g. slam/pose) decoded through the "
                       "registry. Large byte fields are summarised. " + EXIT_HELP)
    e.add_argument("topic", help="topic name, e.g. slam/pose or executive/status")
    e.add_argument("-n", "--count", type=positive_int, default=None, help="stop after N messages")
    e.add_argument("--json", action="store_true", help="one JSON object per line")
    e.add_argument("--timeout", type=seconds, default=None, metavar="S",
                   help="give up after S seconds (exit status 1 and a message if nothing arrived)")
    add_bus_arguments(e)
    e.set_defaults(func=run_echo)


def run_topics(args: argparse.Namespace) -> int:
    import zenoh

    from bus import Bus
    from bus.node import expected_encoding
    from bus_schemas import sk8o_msgs_pb2 as m
    from bus_schemas.registry import TOPICS, split_key

    bus = Bus(bus_config_from_args(args))
    counts: dict[str, int] = defaultdict(int)
    wrong: dict[str, int] = defaultdict(int)
    first: dict[str, float] = {}
    last: dict[str, float] = {}
    diagnostics: dict[str, m.NodeDiagnostics] = {}
    lock = threading.Lock()

    def on_sample(sample: zenoh.Sample) -> None:
        try:
            robot, name = split_key(str(sample.key_expr))
        except ValueError:
            return
        key = f"{robot}:{name}"
        now = time.monotonic()
        t = TOPICS.get(name)
        typed = t is not None and str(sample.encoding) == expected_encoding(t)
        with lock:
            counts[key] += 1
            wrong[key] += not typed
            first.setdefault(key, now)
            last[key] = now
        if name == "diagnostics" and typed:
            d = m.NodeDiagnostics()
            try:
                d.ParseFromString(sample.payload.to_bytes())
            except Exception:  # noqa: BLE001 - a bad report is just not shown
                return
            with lock:
                diagnostics[f"{robot}:{d.node}"] = d

    sub = bus.session.declare_subscriber("sk8o/**", on_sample)
    alive = [str(r.ok.key_expr) for r in bus.session.liveliness().get("sk8o/*/@alive/*", timeout=1.0) if r.ok]
    time.sleep(max(0.0, args.duration))
    sub.undeclare()
    missing = unreached_connect_endpoints(bus)
    bus.close()
    if missing:
        print(f"sk8o topics: nothing answered at {', '.join(missing)} within {args.duration:g} s "
              "(is a router or node listening there?)", file=sys.stderr)
        return 2
    rows = []
    seen_names = set()
    for key in sorted(counts):
        robot, name = key.split(":", 1)
        seen_names.add(name)
        t = TOPICS.get(name)
        span = last[key] - first[key]
        rate = (counts[key] - 1) / span if span > 0 and counts[key] > 1 else 0.0
        type_name = t.type_name if t else "(not in registry)"
        if wrong[key]:
            type_name += f" ({wrong[key]} of another type)"
        rows.append((f"sk8o/{robot}/{name}", type_name, counts[key], rate))
    if args.all:
        for name, t in TOPICS.items():
            if name not in seen_names:
                rows.append((f"sk8o/{bus.robot}/{name}", t.type_name, 0, 0.0))
    if not rows:
        print(f"no sk8o messages in {args.duration:.1f} s")
    else:
        width = max(len(r[0]) for r in rows)
        print(f"{'key':<{width}}  {'type':<26} {'count':>6} {'rate Hz':>8}")
        for key, type_name, count, rate in rows:
            print(f"{key:<{width}}  {type_name:<26} {count:>6} {rate:>8.1f}")
    print("nodes alive: " + (", ".join(a.rsplit("/", 1)[-1] for a in alive) if alive else "none"))
    if diagnostics:
        print()
        from debug.diagnostics import format_diagnostics

        print(format_diagnostics(list(diagnostics.values())))
    return 0




def message_to_dict(msg) -> dict:
    """JSON-friendly dict of a message with big byte fields summarised (images, grids)."""
    from google.protobuf.json_format import MessageToDict

    d = MessageToDict(msg, preserving_proto_field_name=True)

    def shrink(o):
        if isinstance(o, dict):
            return {k: shrink(v) for k, v in o.items()}
        if isinstance(o, list):
            return [shrink(v) for v in o[:50]] + ([f"... {len(o) - 50} more"] if len(o) > 50 else [])
        if isinstance(o, str) and len(o) > 200:
            return f"<{len(o) * 3 // 4} bytes>"
        return o

    return shrink(d)


def run_echo(args: argparse.Namespace) -> int:
    from bus import Bus, Node
    from bus_schemas.registry import UnknownTopicError, topic

    try:
        topic(args.topic)
    except UnknownTopicError as exc:
        print(f"sk8o echo: {exc}", file=sys.stderr)
        return 2
    node = Node("echo", Bus(bus_config_from_args(args)), owns_bus=True)
    missing = unreached_connect_endpoints(node.bus)
    if missing and args.timeout is None:
        print(f"sk8o echo: warning: nothing answers at {', '.join(missing)} yet (still trying)", file=sys.stderr)
    done = threading.Event()
    seen = [0]

    def on_message(r) -> None:
        if done.is_set():
            return
        d = message_to_dict(r.msg)
        if args.json:
            print(json.dumps({"topic": r.topic, "stamp_ns": r.stamp_ns, "seq": r.seq, "sender": r.sender,
                              "msg": d}), flush=True)
        else:
            print(f"--- {r.topic} seq {r.seq} from {r.sender} at {r.stamp_ns / 1e9:.3f} s")
            print(json.dumps(d, indent=2), flush=True)
        seen[0] += 1
        if args.count is not None and seen[0] >= args.count:
            done.set()

    node.subscribe(args.topic, on_message)
    from bus.node import install_signal_handlers

    install_signal_handlers(done)
    done.wait(args.timeout)
    if done.is_set() or seen[0]:
        node.close()
        return 0
    return _nothing_arrived(node, args.topic, args.timeout)


def _nothing_arrived(node: Node, topic_name: str, timeout_s: float) -> int:
    """Say that the timeout passed in silence, and where we listened; 2 if an endpoint never answered."""
    missing = unreached_connect_endpoints(node.bus)
    where = describe_bus(node.bus)
    key = node.bus.key(topic_name)
    node.close()
    if missing:
        print(f"sk8o echo: nothing arrived on {topic_name} within {timeout_s:g} s: nothing answers at "
              f"{', '.join(missing)} (is a router or node listening there?)", file=sys.stderr)
        return 2
    print(f"sk8o echo: nothing arrived on {topic_name} ({key}) within {timeout_s:g} s ({where})", file=sys.stderr)
    return 1
