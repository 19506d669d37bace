"""`sk8o topics` (what is on the bus now, with rates) and `sk8o echo TOPIC` (decoded messages)."""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from collections import defaultdict

from sk8o.busargs import add_bus_arguments, bus_config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("topics", help="list topics on the bus now, with rates, live nodes and their counters",
                       description="Listen for a while and list every sk8o topic seen, its type, count "
                       "and rate (and messages whose declared type is not the topic's), the nodes that "
                       "are alive (liveliness tokens), and each node's diagnostics: messages received "
                       "and dropped by reason, callback errors, overruns, clock skew and warnings.")
    p.add_argument("--duration", type=float, default=2.0, metavar="S", help="listen for S seconds (default 2)")
    p.add_argument("--all", action="store_true", help="also list registry topics not seen")
    add_bus_arguments(p)
    p.set_defaults(func=run_topics)

    e = sub.add_parser("echo", help="print decoded messages of a topic",
                       description="Print every message of TOPIC (e.g. slam/pose) decoded through the "
                       "registry. Large byte fields are summarised.")
    e.add_argument("topic", help="topic name, e.g. slam/pose or executive/status")
    e.add_argument("-n", "--count", type=int, default=None, help="stop after N messages")
    e.add_argument("--json", action="store_true", help="one JSON object per line")
    e.add_argument("--timeout", type=float, default=None, metavar="S", help="give up after S seconds")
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
    bus.close()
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
    node = Node("echo", Bus(bus_config_from_args(args)))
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
    node.close()
    return 0 if seen[0] or args.count is None else 1
