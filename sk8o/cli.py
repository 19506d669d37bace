"""The `sk8o` command line.

Exit status, the same for every command: 0 done and the outcome is good; 1 done and the outcome
is negative (validate found errors, the mission failed, the executive refused a command, nothing
answered); 2 not done: command-line misuse, or an input that is missing, unreadable or invalid
(mission, world, recording, config), or a bus that cannot be opened. 130 on Ctrl-C.

Each subcommand lives in its own module in `sk8o/commands/`, which defines
`register(subparsers)`; a module that fails to import still shows up and says why (exit status 2).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
from typing import NoReturn

import sk8o.commands as commands_pkg


class OneLineErrorParser(argparse.ArgumentParser):
    """Command-line misuse is one line and exit status 2, not argparse's usage block: the line names
    the command and where its options are explained. Subcommands inherit the class."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message} (see '{self.prog} --help')", file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(
        prog="sk8o",
        description="Autonomy stack and mission executive of the SK8O wheel-legged robot.",
        epilog="Run 'sk8o COMMAND --help' for a command's options. Bus options (--connect, --listen, "
        "--mode, --robot, --bus-config) are shared by every command that talks to the bus.",
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands_pkg.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        try:
            module = importlib.import_module(f"sk8o.commands.{info.name}")
        except Exception as exc:  # noqa: BLE001 - one broken command must not take the CLI down
            _broken(sub, info.name, exc)
            continue
        register = getattr(module, "register", None)
        if register is None:
            continue
        register(sub)
    return parser


def _broken(sub: argparse._SubParsersAction, name: str, exc: Exception) -> None:
    p = sub.add_parser(name.replace("_", "-"), help=f"(failed to load: {type(exc).__name__})")
    p.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)

    def run(args: argparse.Namespace) -> int:  # noqa: ARG001
        print(f"sk8o {name}: this command failed to load: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2

    p.set_defaults(func=run)


def _not_available(name: str, what: str):
    def run(args: argparse.Namespace) -> int:  # noqa: ARG001
        print(f"sk8o {name}: '{what}' is not available in this version yet.", file=sys.stderr)
        return 2

    return run


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    from bus.node import BusOpenError

    try:
        return int(args.func(args) or 0)
    except BusOpenError as exc:
        print(f"sk8o {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
