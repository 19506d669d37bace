"""`sk8o replay FILE.mcap`: re-publish a recording on the bus, on its recorded clock."""

from __future__ import annotations

import argparse
import sys
import threading
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args, positive_seconds, seconds

KEYS_HELP = "keys: space pause/resume, s step one message (paused), q quit"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay", help="re-publish a recording on the bus",
        description="Publish a recording's messages unchanged (bytes, stamps, sequence numbers) in "
        "recorded order, paced by their log times, with the recorded time on the 'clock' topic. Waits "
        f"for a subscriber before the first message. On a terminal: {KEYS_HELP}.")
    p.add_argument("file", type=Path, help="MCAP recording")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed (default 1.0 = real time)")
    p.add_argument("--loop", action="store_true", help="start again at the end, until Ctrl-C")
    p.add_argument("--start-offset", type=seconds, default=0.0, metavar="S", help="skip the first S seconds")
    p.add_argument("--duration", type=positive_seconds, default=None, metavar="S", help="play only S seconds")
    p.add_argument("--topics", nargs="+", metavar="PATTERN", default=(), help="only these topics (globs)")
    p.add_argument("--exclude", nargs="+", metavar="PATTERN", default=(), help="leave out these topics (globs)")
    p.add_argument("--start-paused", action="store_true", help="wait for space (or s to step) before playing")
    p.add_argument("--wait", type=seconds, default=10.0, metavar="S",
                   help="wait up to S seconds for a subscriber before the first message (default 10)")
    p.add_argument("--no-wait", action="store_true", help="start at once, even with nobody listening")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def _keyboard(replayer, done: threading.Event) -> None:
    """Single-key control on a terminal (cbreak mode, restored on exit)."""
    import select
    import termios
    import tty

    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd)
        while not done.is_set():
            ready, _, _ = select.select([sys.stdin], [], [], 0.2)
            if not ready:
                continue
            key = sys.stdin.read(1)
            if key == " ":
                replayer.toggle()
                print("paused" if replayer.paused else "playing", file=sys.stderr)
            elif key in ("s", "."):
                replayer.step()
            elif key in ("q", "\x1b"):
                replayer.stop()
                return
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)


def run(args: argparse.Namespace) -> int:
    from bus import Bus, Node
    from bus.node import install_signal_handlers
    from bus.replay import Replayer, ReplayError, ReplayOptions
    from common.clock import ReplayClock
    from sk8o.commands._inputs import recording_problem

    options = ReplayOptions(rate=args.rate, loop=args.loop, start_offset_s=args.start_offset,
                            duration_s=args.duration, topics=args.topics, exclude=args.exclude,
                            start_paused=args.start_paused,
                            wait_for_subscribers_s=None if args.no_wait else args.wait)
    problem = recording_problem(args.file)  # before opening a session: nothing to replay
    if problem is not None:
        print(f"sk8o replay: {problem}", file=sys.stderr)
        return 2
    node = Node("replay", Bus(bus_config_from_args(args)), clock=ReplayClock())
    done = threading.Event()
    keys: threading.Thread | None = None
    try:
        replayer = Replayer(node, args.file, options)
        install_signal_handlers(node.stop_event)

        def stop_on_signal() -> None:
            node.stop_event.wait()
            replayer.stop()

        threading.Thread(target=stop_on_signal, daemon=True).start()
        if sys.stdin.isatty():
            print(KEYS_HELP, file=sys.stderr)
            keys = threading.Thread(target=_keyboard, args=(replayer, done), daemon=True)
            keys.start()
        stats = replayer.run()
    except ReplayError as exc:
        print(f"sk8o replay: {exc}", file=sys.stderr)
        return 2
    finally:
        done.set()
        if keys is not None:
            keys.join(timeout=1.0)  # restores the terminal mode
        node.stop_event.set()
        node.close()
    skipped = f", skipped non-bus channels {sorted(stats.skipped_channels)}" if stats.skipped_channels else ""
    n = len(stats.per_topic)
    print(f"replayed {stats.published} messages on {n} topic{'s' if n != 1 else ''} in {stats.wall_s:.1f} s "
          f"({stats.loops} pass{'es' if stats.loops != 1 else ''}){skipped}")
    return 0
